// The final bundle adjustment: its residual is COLMAP's projection, it recovers
// a perturbed synthetic model, and in the mapper it lowers the reprojection and
// rotation errors of the epipolar stages.
#include "colmap_ext/global_sfm/bundle_adjustment.h"

#include <random>

#include <gtest/gtest.h>

#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/synthetic/synthetic_database.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

TEST(BundleAdjustment, ResidualMatchesCameraProjection) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::vector<std::pair<CameraModelId, std::vector<double>>> models = {
      {CameraModelId::kSimplePinhole, {800, 500, 380}},
      {CameraModelId::kSimpleRadial, {800, 500, 380, -0.07}},
      {CameraModelId::kRadial, {800, 500, 380, -0.07, 0.02}}};
  for (const auto& [model, params] : models) {
    Camera camera;
    camera.model_id = model;
    camera.width = 1000;
    camera.height = 760;
    camera.params = params;
    for (int k = 0; k < 20; ++k) {
      const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized())),
                         Eigen::Vector3d(u(rng), u(rng), u(rng)));
      const Eigen::Vector3d in_cam(0.5 * u(rng), 0.5 * u(rng), 2 + u(rng));
      const Eigen::Vector3d xyz = pose.Inverse() * in_cam;
      const Eigen::Vector2d observed(u(rng) * 500 + 500, u(rng) * 380 + 380);
      Eigen::Vector2d residual;
      ASSERT_TRUE(BundleAdjustmentResidual(camera, pose, xyz, observed, &residual));
      const auto projected = camera.ProjectPoint(in_cam);
      ASSERT_TRUE(projected.has_value());
      EXPECT_LT((residual - (*projected - observed)).norm(), 1e-8) << camera.ModelName();
    }
  }
  Camera opencv = Camera::Create(1, CameraModelId::kOpenCV, 800, 1000, 760);
  Eigen::Vector2d residual;
  EXPECT_FALSE(BundleAdjustmentResidual(opencv, Rigid3d(), Eigen::Vector3d(0, 0, 1), Eigen::Vector2d(0, 0), &residual));
}

TEST(BundleAdjustment, RecoversAPerturbedSyntheticModel) {
  SyntheticDatabaseOptions scene_options;
  scene_options.num_images = 30;
  scene_options.num_points = 2000;
  scene_options.keep_probability = 0.3;
  const SyntheticDatabase scene = SynthesizeDatabase(scene_options);
  Reconstruction model = scene.ground_truth;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 1);
  for (const image_t id : model.ImageIds()) {
    Image& image = model.GetImage(id);
    const Eigen::Vector3d axis(noise(rng), noise(rng), noise(rng));
    const Eigen::Vector3d center = image.ProjectionCenter() + 0.02 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    image.cam_from_world.rotation =
        (Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * M_PI / 180, axis.normalized())) * image.cam_from_world.rotation).normalized();
    image.cam_from_world.translation = -(image.cam_from_world.rotation * center);
  }
  for (const point3D_t id : model.Point3DIds()) {
    model.GetPoint3D(id).xyz += 0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  Camera& camera = model.GetCamera(model.CameraIds()[0]);
  ASSERT_EQ(camera.model_id, CameraModelId::kSimpleRadial);
  camera.params[0] *= 1.02;
  camera.params[3] = 0;
  const PoseEvaluation before = EvaluatePoses(model, scene.ground_truth);
  const double error_before = model.ComputeMeanReprojectionError();

  BundleAdjustmentSummary summary;
  RunBundleAdjustment(BundleAdjustmentOptions(), &model, &summary);
  model.Verify();
  const PoseEvaluation after = EvaluatePoses(model, scene.ground_truth);
  EXPECT_GT(before.median_rotation_error, 0.1);
  EXPECT_LT(after.median_rotation_error, 0.02);
  EXPECT_GT(error_before, 5.0);
  // 0.5 px Gaussian noise per coordinate: mean norm 0.63 px.
  EXPECT_LT(summary.final_mean_error, 0.75);
  EXPECT_NEAR(summary.final_mean_error, model.ComputeMeanReprojectionError(), 1e-9);
  const Camera& refined = model.GetCamera(model.CameraIds()[0]);
  EXPECT_NEAR(refined.params[0], scene_options.focal_length, 0.003 * scene_options.focal_length);
  EXPECT_NEAR(refined.params[3], scene_options.k1, 0.005);
  EXPECT_EQ(summary.num_points, model.NumPoints3D());
  EXPECT_GE(summary.num_points, 0.95 * scene.ground_truth.NumPoints3D());
}

// The scene of RecoversAPerturbedSyntheticModel with poses, points and focal perturbed.
Reconstruction PerturbedModel(const SyntheticDatabase& scene, unsigned seed) {
  Reconstruction model = scene.ground_truth;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1);
  for (const image_t id : model.ImageIds()) {
    Image& image = model.GetImage(id);
    const Eigen::Vector3d axis(noise(rng), noise(rng), noise(rng));
    image.cam_from_world.rotation =
        (Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * M_PI / 180, axis.normalized())) * image.cam_from_world.rotation).normalized();
  }
  for (const point3D_t id : model.Point3DIds()) {
    model.GetPoint3D(id).xyz += 0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  model.GetCamera(model.CameraIds()[0]).params[0] *= 1.01;
  return model;
}

SyntheticDatabase SmallScene() {
  SyntheticDatabaseOptions scene_options;
  scene_options.num_images = 30;
  scene_options.num_points = 2000;
  scene_options.keep_probability = 0.3;
  return SynthesizeDatabase(scene_options);
}

TEST(BundleAdjustment, AutoPrincipalPointFreesOnlyAnOffCentreOne) {
  const SyntheticDatabase scene = SmallScene();
  const Camera& truth = scene.ground_truth.Cameras().begin()->second;
  // The data are centred: the test reverts.
  Reconstruction centred = PerturbedModel(scene, 3);
  BundleAdjustmentSummary summary;
  RunBundleAdjustment(BundleAdjustmentOptions(), &centred, &summary);
  EXPECT_FALSE(summary.principal_point_refined);
  EXPECT_LT(summary.principal_point_statistic, 20);
  EXPECT_EQ(centred.Cameras().begin()->second.params[1], truth.params[1]);
  // The model's centre 10 px off the data's: freed and recovered.
  Reconstruction off = PerturbedModel(scene, 3);
  Camera& camera = off.GetCamera(off.CameraIds()[0]);
  camera.params[1] += 8;
  camera.params[2] -= 6;
  RunBundleAdjustment(BundleAdjustmentOptions(), &off, &summary);
  EXPECT_TRUE(summary.principal_point_refined);
  EXPECT_GT(summary.principal_point_statistic, 200);
  EXPECT_NEAR(camera.params[1], truth.params[1], 1.0);
  EXPECT_NEAR(camera.params[2], truth.params[2], 1.0);
  EXPECT_LT(summary.final_mean_error, 0.75);
}

TEST(BundleAdjustment, LinearSolversAgree) {
  const SyntheticDatabase scene = SmallScene();
  std::vector<double> errors, rotation_errors;
  for (const BundleAdjustmentLinearSolver solver :
       {BundleAdjustmentLinearSolver::kDenseSchur, BundleAdjustmentLinearSolver::kSparseSchur,
        BundleAdjustmentLinearSolver::kIterativeSchur}) {
    Reconstruction model = PerturbedModel(scene, 5);
    BundleAdjustmentOptions options;
    options.linear_solver = solver;
    BundleAdjustmentSummary summary;
    RunBundleAdjustment(options, &model, &summary);
    errors.push_back(summary.final_mean_error);
    rotation_errors.push_back(EvaluatePoses(model, scene.ground_truth).median_rotation_error);
    EXPECT_LT(rotation_errors.back(), 0.02) << EnumToName(solver);
  }
  for (size_t k = 1; k < errors.size(); ++k) {
    EXPECT_NEAR(errors[k], errors[0], 1e-4);
    EXPECT_NEAR(rotation_errors[k], rotation_errors[0], 1e-3);
  }
  BundleAdjustmentOptions bad;
  bad.linear_solver = static_cast<BundleAdjustmentLinearSolver>(9);  // no name: only a cast makes one
  EXPECT_FALSE(bad.Check());
}

TEST(BundleAdjustment, SubsetSolveStillRefinesEveryPoint) {
  SyntheticDatabaseOptions scene_options;
  scene_options.num_images = 20;
  scene_options.num_points = 1500;
  scene_options.keep_probability = 0.3;
  const SyntheticDatabase scene = SynthesizeDatabase(scene_options);
  Reconstruction model = scene.ground_truth;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 1);
  for (const point3D_t id : model.Point3DIds()) {
    model.GetPoint3D(id).xyz += 0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  BundleAdjustmentOptions options;
  options.max_num_observations = model.ComputeNumObservations() / 4;
  options.max_num_observations_per_image = 0;
  BundleAdjustmentSummary summary;
  RunBundleAdjustment(options, &model, &summary);
  EXPECT_LT(summary.num_points_in_solve, summary.num_points / 2);
  EXPECT_GT(summary.num_points_in_solve, 0u);
  EXPECT_LT(summary.final_mean_error, 0.75);
  // Points outside the joint solve are refined too: none keeps a large error.
  size_t num_bad = 0;
  for (const auto& [id, point] : model.Points3D()) num_bad += point.error > 2.0 ? 1 : 0;
  EXPECT_LT(num_bad, model.NumPoints3D() / 100);
}

// The poses of a subset solve are refined from all observations afterwards:
// about as accurate as the full solve (the subset alone is ~sqrt(4) worse).
TEST(BundleAdjustment, SubsetSolveKeepsThePoseAccuracy) {
  const SyntheticDatabase scene = SmallScene();
  BundleAdjustmentOptions options;
  options.max_reprojection_error = 0;
  Reconstruction full = PerturbedModel(scene, 5);
  RunBundleAdjustment(options, &full);
  options.max_num_observations = full.ComputeNumObservations() / 4;
  options.max_num_observations_per_image = 0;
  Reconstruction subset = PerturbedModel(scene, 5), subset_alone = subset;
  BundleAdjustmentSummary summary;
  RunBundleAdjustment(options, &subset, &summary);
  EXPECT_LT(summary.num_points_in_solve, summary.num_points / 2);
  options.num_refinement_rounds = 0;
  RunBundleAdjustment(options, &subset_alone);
  const double full_error = EvaluatePoses(full, scene.ground_truth).median_rotation_error;
  const double subset_error = EvaluatePoses(subset, scene.ground_truth).median_rotation_error;
  const double alone_error = EvaluatePoses(subset_alone, scene.ground_truth).median_rotation_error;
  EXPECT_LT(subset_error, 1.15 * full_error);
  EXPECT_LT(subset_error, alone_error);
}

// The joint solve's bound grows with the images: max(max_num_observations,
// max_num_observations_per_image x images).
TEST(BundleAdjustment, SubsetBoundGrowsWithTheImages) {
  const SyntheticDatabase scene = SmallScene();
  Reconstruction model = PerturbedModel(scene, 5);
  const size_t total = model.ComputeNumObservations();
  BundleAdjustmentOptions options;
  options.max_reprojection_error = 0;
  options.max_num_observations = 100;
  options.max_num_observations_per_image = total / (4 * model.NumImages());
  BundleAdjustmentSummary summary;
  RunBundleAdjustment(options, &model, &summary);
  EXPECT_LT(summary.num_points_in_solve, summary.num_points / 2);
  EXPECT_GT(summary.num_points_in_solve, summary.num_points / 8);
  // A per-image bound beyond the model's observations: all points in the solve.
  Reconstruction whole = PerturbedModel(scene, 5);
  options.max_num_observations_per_image = total;
  RunBundleAdjustment(options, &whole, &summary);
  EXPECT_EQ(summary.num_points_in_solve, summary.num_points);
}

TEST(BundleAdjustment, LowersTheMapperErrors) {
  testing::TempDir dir;
  SyntheticDatabaseOptions scene_options;
  scene_options.num_images = 40;
  scene_options.num_points = 3000;
  const SyntheticDatabase scene = SynthesizeDatabaseFiles(scene_options, dir.File("database.db"), "");
  FirstOrderMapperOptions options;
  options.skip_bundle_adjustment = true;
  FirstOrderMapperSummary without_summary, with_summary;
  const Reconstruction without = RunFirstOrderMapping(dir.File("database.db"), options, &without_summary);
  options.skip_bundle_adjustment = false;
  const Reconstruction with = RunFirstOrderMapping(dir.File("database.db"), options, &with_summary);
  with.Verify();
  const PoseEvaluation eval_without = EvaluatePoses(without, scene.ground_truth);
  const PoseEvaluation eval_with = EvaluatePoses(with, scene.ground_truth);
  EXPECT_EQ(eval_with.num_registered, scene_options.num_images);
  EXPECT_LT(with.ComputeMeanReprojectionError(), without.ComputeMeanReprojectionError());
  EXPECT_NEAR(with_summary.mean_reprojection_error, with.ComputeMeanReprojectionError(), 1e-9);
  EXPECT_LT(eval_with.median_rotation_error, 0.8 * eval_without.median_rotation_error);
  EXPECT_GE(with.NumPoints3D(), 0.95 * without.NumPoints3D());
}

}  // namespace
}  // namespace salientgs
