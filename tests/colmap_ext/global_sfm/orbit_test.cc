// An object-centric orbit rendered by our synthetic renderer, matched by the
// real COLMAP 3.8 (SIFT + exhaustive matching, CPU), mapped by the first-order
// mapper: the capture that 3D Gaussian Splatting users make most. Every camera
// is at the same distance from the point that every optical axis passes
// through, the two-view focal degeneracy, so the focal cannot be voted from
// pairs: the database's 1.2 x width is 24 % off and the mapper must find the
// true focal through its bundle adjustment and a second pass of the global
// stages with it.
//
// COLMAP's two-view verification is not deterministic (its RANSAC seeds a
// thread-local generator from the clock), so the verified pairs differ a
// little between runs; the bounds below are the behaviour asked of the mapper
// (focal within 2 %, every rotation within 0.5 deg), which it meets on every
// such database with a wide margin, not bounds fitted to one run.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/synthetic/synthetic_scene.h"
#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

SyntheticSceneOptions OrbitSceneOptions() {
  SyntheticSceneOptions options;
  options.num_views = 30;
  options.width = 320;
  options.height = 320;
  options.horizontal_fov_degrees = 35.0;
  // A ring at one height, every camera aimed at the same point.
  options.ring_radius = 6.0;
  options.camera_height = 3.5;
  options.height_variation = 0.0;
  options.look_at_height = 0.5;
  options.look_at_jitter = 0.0;
  // A compact object: a small pedestal with two boxes and a cylinder, sky around it.
  options.ground_half_extent = 1.4;
  options.object_area_radius = 1.1;
  options.num_boxes = 2;
  options.num_cylinders = 1;
  options.num_points = 2000;
  options.seed = 3;
  return options;
}

struct OrbitRun {
  testing::TempDir dir;
  SyntheticScene scene;
  std::string database_path;
};

// Rendered and matched once per test binary; nullptr when COLMAP is absent.
const OrbitRun* GetOrbitRun(std::string* why) {
  if (testing::RealColmapExecutable().empty()) {
    *why = "the real COLMAP binary is absent (apt-get install colmap)";
    return nullptr;
  }
  static std::unique_ptr<OrbitRun> run;
  if (!run) {
    auto r = std::make_unique<OrbitRun>();
    const SyntheticSceneOptions options = OrbitSceneOptions();
    r->scene = SynthesizeScene(options);
    WriteSyntheticScene(r->scene, r->dir.path(), options);
    r->database_path = r->dir.File("database.db");
    ColmapRunOptions extract;
    extract.log_path = r->dir.File("feature_extractor.log");
    // No camera parameters: COLMAP's default focal (1.2 x the larger side), no prior.
    RunColmapCommand("feature_extractor",
                     {"--database_path", r->database_path, "--image_path", r->dir.File("images"),
                      "--ImageReader.single_camera", "1", "--SiftExtraction.num_threads", "2",
                      "--SiftExtraction.use_gpu", "0"},
                     extract);
    ColmapRunOptions match;
    match.log_path = r->dir.File("exhaustive_matcher.log");
    RunColmapCommand("exhaustive_matcher",
                     {"--database_path", r->database_path, "--SiftMatching.num_threads", "2",
                      "--SiftMatching.use_gpu", "0"},
                     match);
    run = std::move(r);
  }
  return run.get();
}

#define GET_ORBIT_OR_SKIP(run)                         \
  std::string skip_reason;                             \
  const OrbitRun* run = nullptr;                       \
  ASSERT_NO_THROW(run = GetOrbitRun(&skip_reason));    \
  if (run == nullptr) GTEST_SKIP() << skip_reason

FirstOrderMapperOptions MapperOptions() {
  FirstOrderMapperOptions options;
  options.num_threads = 2;
  return options;
}

TEST(OrbitCapture, RecoversTheFocalAndEveryRotation) {
  GET_ORBIT_OR_SKIP(run);
  FirstOrderMapperSummary summary;
  const Reconstruction model = RunFirstOrderMapping(run->database_path, MapperOptions(), &summary);
  const PoseEvaluation eval = EvaluatePoses(model, run->scene.ground_truth);
  const double true_focal = run->scene.ground_truth.GetCamera(1).MeanFocalLength();
  ASSERT_EQ(model.NumCameras(), 1u);
  const double focal = model.Cameras().begin()->second.MeanFocalLength();
  std::cout << "orbit: " << eval.ToJson() << ", true focal " << true_focal << std::endl;
  EXPECT_EQ(eval.num_registered, OrbitSceneOptions().num_views);
  EXPECT_NEAR(focal, true_focal, 0.02 * true_focal);
  EXPECT_LT(eval.max_rotation_error, 0.5);
  EXPECT_LT(eval.median_rotation_error, 0.25);
  // The vote is refused on the degenerate ring, so the first pass starts from
  // the database focal and the second from the bundle-adjusted one.
  ASSERT_EQ(summary.camera_groups.size(), 1u);
  EXPECT_GE(summary.num_intrinsics_passes, 2);
  EXPECT_NEAR(summary.camera_groups[0].initial_focal_length, true_focal, 0.02 * true_focal);
  // No reason to call the model suspect: the two-view rotations agree with it.
  for (const std::string& reason : summary.suspect_reasons) ADD_FAILURE() << "suspect: " << reason;
  EXPECT_GT(summary.num_checked_pairs, 20);
  EXPECT_LT(summary.num_disagreeing_pairs, 0.2 * summary.num_checked_pairs);
}

TEST(OrbitCapture, OneIntrinsicsPassKeepsTheDatabaseFocalForTheGlobalStages) {
  GET_ORBIT_OR_SKIP(run);
  FirstOrderMapperOptions options = MapperOptions();
  options.max_num_intrinsics_passes = 1;
  FirstOrderMapperSummary summary;
  RunFirstOrderMapping(run->database_path, options, &summary);
  ASSERT_EQ(summary.camera_groups.size(), 1u);
  EXPECT_EQ(summary.num_intrinsics_passes, 1);
  EXPECT_EQ(summary.camera_groups[0].focal.source, FocalEstimate::Source::kDatabase);
  EXPECT_EQ(summary.camera_groups[0].initial_focal_length, 1.2 * 320);
}

TEST(OrbitCapture, StrictTurnsASuspectModelIntoAnError) {
  GET_ORBIT_OR_SKIP(run);
  // The true FOV (35 deg) below the plausible range makes the model suspect.
  FirstOrderMapperOptions options = MapperOptions();
  options.suspect_min_fov = 40.0;
  FirstOrderMapperSummary summary;
  EXPECT_NO_THROW(RunFirstOrderMapping(run->database_path, options, &summary));
  ASSERT_EQ(summary.suspect_reasons.size(), 1u);
  EXPECT_NE(summary.suspect_reasons[0].find("implausible horizontal FOV"), std::string::npos)
      << summary.suspect_reasons[0];
  options.strict = true;
  try {
    RunFirstOrderMapping(run->database_path, options);
    FAIL() << "strict mode accepted a suspect model";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("suspect"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("FOV"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace salientgs
