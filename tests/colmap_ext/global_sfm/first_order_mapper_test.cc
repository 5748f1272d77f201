// End-to-end: synthetic COLMAP databases (colmap_ext/synthetic) -> mapper ->
// model, checked against the ground truth (the mapper's acceptance criteria).
#include "colmap_ext/global_sfm/first_order_mapper.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <fstream>

#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/synthetic/synthetic_database.h"
#include "colmap_ext/util/file.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

struct MapperRun {
  SyntheticDatabase scene;
  Reconstruction model;
  PoseEvaluation eval;
  FirstOrderMapperSummary summary;
};

MapperRun RunOnSyntheticScene(const SyntheticDatabaseOptions& scene_options,
                              const FirstOrderMapperOptions& mapper_options = {}) {
  testing::TempDir dir;
  MapperRun run;
  run.scene = SynthesizeDatabaseFiles(scene_options, dir.File("database.db"), "");
  run.model = RunFirstOrderMapping(dir.File("database.db"), mapper_options, &run.summary);
  run.model.Verify();
  run.eval = EvaluatePoses(run.model, run.scene.ground_truth);
  return run;
}

double FocalOfImage(const Reconstruction& model, const std::string& name) {
  const Image* image = model.FindImageWithName(name);
  return image ? model.GetCamera(image->camera_id).MeanFocalLength() : 0.0;
}

TEST(FirstOrderMapper, ExactSceneRegistersEverythingAccurately) {
  SyntheticDatabaseOptions options;  // scene A: 80 images, 6000 points, k1 -0.05, 0.5 px noise
  const MapperRun run = RunOnSyntheticScene(options);
  EXPECT_EQ(run.eval.num_registered, options.num_images);
  EXPECT_LT(run.eval.median_rotation_error, 0.05);
  EXPECT_LT(run.eval.median_relative_translation_error, 0.1);
  EXPECT_NEAR(FocalOfImage(run.model, run.scene.images[0].name), options.focal_length, 0.005 * options.focal_length);
  const Camera& camera = run.model.GetCamera(run.model.GetImage(run.scene.images[0].image_id).camera_id);
  ASSERT_EQ(camera.model_id, CameraModelId::kSimpleRadial);
  // The division model's SIMPLE_RADIAL fit of Brown k1 = -0.05 (reference: -0.045).
  EXPECT_NEAR(camera.params[3], -0.047, 0.01);
  EXPECT_GE(run.model.NumPoints3D(), 0.9 * run.scene.ground_truth.NumPoints3D());
  EXPECT_LT(run.model.ComputeMeanReprojectionError(), 1.0);
}

// The centres from the tracks' camera-to-point rays, with the rounds that re-position from
// the adjusted rotations: as accurate as from the pairs' directions.
TEST(FirstOrderMapper, PositionsFromPointsRegisterEverythingAccurately) {
  SyntheticDatabaseOptions options;  // scene A
  FirstOrderMapperOptions mapper;
  mapper.position_from_points = true;
  const MapperRun run = RunOnSyntheticScene(options, mapper);
  EXPECT_EQ(run.eval.num_registered, options.num_images);
  EXPECT_LT(run.eval.median_rotation_error, 0.05);
  EXPECT_LT(run.eval.median_relative_translation_error, 0.1);
  EXPECT_NEAR(FocalOfImage(run.model, run.scene.images[0].name), options.focal_length, 0.005 * options.focal_length);
  EXPECT_TRUE(run.summary.suspect_reasons.empty());
  bool positioned = false;
  for (const auto& [stage, seconds] : run.summary.stage_seconds) {
    positioned = positioned || stage.find("global positioning with the adjusted rotations") != std::string::npos;
  }
  EXPECT_TRUE(positioned) << "the second positioning round did not run";
}

TEST(FirstOrderMapper, ThreadCountIsTheCallersAgainAfterwards) {
  const SyntheticDatabaseOptions options;  // scene A
  FirstOrderMapperOptions mapper;
  mapper.num_threads = 1;
  omp_set_num_threads(2);
  const MapperRun run = RunOnSyntheticScene(options, mapper);
  EXPECT_EQ(run.eval.num_registered, options.num_images);
  EXPECT_EQ(omp_get_max_threads(), 2);
}

class FirstOrderMapperOutliers : public ::testing::TestWithParam<double> {};

TEST_P(FirstOrderMapperOutliers, WrongEpipolarConsistentMatchesKeepTracks) {
  SyntheticDatabaseOptions options;
  options.epipolar_outlier_fraction = GetParam();
  const MapperRun run = RunOnSyntheticScene(options);
  EXPECT_EQ(run.eval.num_registered, options.num_images);
  EXPECT_LT(run.eval.median_rotation_error, 0.1);
  EXPECT_GE(run.model.NumPoints3D(), 0.8 * run.scene.ground_truth.NumPoints3D());
  EXPECT_NEAR(FocalOfImage(run.model, run.scene.images[0].name), options.focal_length, 0.01 * options.focal_length);
}

INSTANTIATE_TEST_SUITE_P(OutlierFractions, FirstOrderMapperOutliers, ::testing::Values(0.03, 0.10));

TEST(FirstOrderMapper, TwoCamerasAreBothCalibrated) {
  SyntheticDatabaseOptions options;
  options.multi_camera = true;
  options.num_images = 120;
  const MapperRun run = RunOnSyntheticScene(options);
  EXPECT_EQ(run.eval.num_registered, options.num_images);
  EXPECT_EQ(run.model.NumCameras(), 2u);
  EXPECT_LT(run.eval.median_rotation_error, 0.05);
  EXPECT_NEAR(FocalOfImage(run.model, run.scene.images[0].name), options.focal_length, 0.005 * options.focal_length);
  EXPECT_NEAR(FocalOfImage(run.model, run.scene.images[1].name), options.second_focal_length,
              0.005 * options.second_focal_length);
}

// Which of three disjoint arcs of the ring an image id belongs to: 1-16, 17-34, 35-36.
int ArcOf(image_t id) { return id <= 16 ? 0 : (id <= 34 ? 1 : 2); }

TEST(FirstOrderMapper, DisconnectedComponentsAreEachReconstructed) {
  testing::TempDir dir;
  SyntheticDatabaseOptions options;
  options.num_images = 36;
  options.num_points = 3000;
  options.keep_probability = 0.3;
  const SyntheticDatabase scene = SynthesizeDatabaseFiles(options, dir.File("database.db"), "");
  {
    Database db(dir.File("database.db"));
    for (auto& [pair_id, geometry] : db.ReadTwoViewGeometries()) {
      const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
      if (ArcOf(id1) != ArcOf(id2)) db.DeleteTwoViewGeometry(id1, id2);
    }
  }
  FirstOrderMapperSummary summary;
  const std::vector<Reconstruction> models =
      RunFirstOrderMappingComponents(dir.File("database.db"), FirstOrderMapperOptions(), &summary);
  // Arcs 1 and 0, largest first; the 2-image arc is below min_model_size (3).
  ASSERT_EQ(models.size(), 2u);
  EXPECT_EQ(summary.num_components, 3);
  EXPECT_EQ(summary.num_images_in_small_components, 2);
  EXPECT_EQ(summary.num_registered_images, 34);
  const int expected_arc[2] = {1, 0};
  const size_t expected_size[2] = {18, 16};
  for (int k = 0; k < 2; ++k) {
    models[k].Verify();
    EXPECT_EQ(models[k].NumImages(), expected_size[k]);
    EXPECT_EQ(summary.models[k].num_registered_images, static_cast<int>(expected_size[k]));
    for (const auto& [id, image] : models[k].Images()) EXPECT_EQ(ArcOf(id), expected_arc[k]) << image.name;
    const PoseEvaluation eval = EvaluatePoses(models[k], scene.ground_truth);
    EXPECT_EQ(eval.num_registered, static_cast<int>(expected_size[k]));
    EXPECT_LT(eval.median_rotation_error, 0.1);
    EXPECT_GT(models[k].NumPoints3D(), 100u);
  }

  // Written as output/0 and output/1; the models of an earlier run in 2 and 3 are removed, but a
  // user's own file in 3 stays (with its folder).
  const std::string output = dir.File("sparse");
  WriteModelAtomically(JoinPaths(output, "2"), models[1]);
  WriteModel(JoinPaths(output, "3"), models[1], ModelFormat::kText);
  std::ofstream(JoinPaths(output, "3/notes.txt")) << "mine";
  WriteFirstOrderModels(output, models);
  EXPECT_EQ(ReadModel(JoinPaths(output, "0")).NumImages(), 18u);
  EXPECT_EQ(ReadModel(JoinPaths(output, "1")).NumImages(), 16u);
  EXPECT_FALSE(ExistsDir(JoinPaths(output, "2")));
  EXPECT_EQ(ReadTextFile(JoinPaths(output, "3/notes.txt")), "mine");
  EXPECT_FALSE(ExistsFile(JoinPaths(output, "3/cameras.txt")));
  EXPECT_FALSE(ExistsFile(JoinPaths(output, "3/images.txt")));
}

}  // namespace
}  // namespace salientgs
