// Real scenes (../shared/data): COLMAP SIFT + exhaustive matching at reduced
// resolution, then the first-order mapper, checked against the gt/ model.
// Skips with a reason when the shared data or the COLMAP binary is absent.
#include <gtest/gtest.h>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/file.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

class StrechaScene : public ::testing::TestWithParam<const char*> {};

TEST_P(StrechaScene, EveryImageRegistered) {
  SKIP_WITHOUT_SHARED_DATA();
  SKIP_WITHOUT_COLMAP();
  const std::string scene = JoinPaths(testing::SharedDataDir(), GetParam());
  if (!ExistsDir(JoinPaths(scene, "images"))) GTEST_SKIP() << scene << " is absent";
  testing::TempDir dir;
  const std::string db = dir.File("database.db");
  // 800 px keeps the CI time small (a few seconds of SIFT per image on 2 cores).
  RunColmapCommand("feature_extractor", {"--database_path", db, "--image_path", JoinPaths(scene, "images"),
                                         "--ImageReader.single_camera", "1", "--SiftExtraction.max_image_size", "800",
                                         "--SiftExtraction.num_threads", "2"});
  RunColmapCommand("exhaustive_matcher", {"--database_path", db, "--SiftMatching.num_threads", "2"});
  FirstOrderMapperSummary summary;
  const Reconstruction model = RunFirstOrderMapping(db, FirstOrderMapperOptions(), &summary);
  model.Verify();
  const Reconstruction gt = ReadModelText(JoinPaths(scene, "gt"));
  const PoseEvaluation ev = EvaluatePoses(model, gt);
  RecordProperty("pose_evaluation", ev.ToJson());
  std::cout << GetParam() << ": " << ev.ToJson() << std::endl;
  EXPECT_EQ(ev.num_registered, ev.num_gt_images);
  EXPECT_LT(ev.median_rotation_error, 1.0);
  EXPECT_GT(ev.auc5, 50.0);
}

INSTANTIATE_TEST_SUITE_P(Strecha, StrechaScene, ::testing::Values("fountain-P11", "Herz-Jesus-P8"));

}  // namespace
}  // namespace salientgs
