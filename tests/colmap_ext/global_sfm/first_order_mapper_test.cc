// End-to-end: synthetic COLMAP databases (colmap_ext/synthetic) -> mapper ->
// model, checked against the ground truth (issue 4 acceptance criteria).
#include "colmap_ext/global_sfm/first_order_mapper.h"

#include <gtest/gtest.h>

#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/synthetic/synthetic_database.h"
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

}  // namespace
}  // namespace salientgs
