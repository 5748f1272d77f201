// `colmap synthesize_scene` through the front-end binary: outputs, exit codes
// and error messages (the command boundary of colmap_ext/exe/synthesize_scene.cc).
#include <gtest/gtest.h>

#include "colmap_ext/io/database.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/subprocess.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace testing {
namespace {

SubprocessResult RunFrontEnd(const TempDir& dir, std::vector<std::string> args, const std::string& log_name) {
  const std::string exe = FrontEndExecutable();
  EXPECT_TRUE(ExistsFile(exe)) << exe << " is missing: build the colmap_frontend target";
  args.insert(args.begin(), {exe, "synthesize_scene"});
  SubprocessOptions options;
  options.log_path = dir.File(log_name);
  return RunSubprocess(args, options);
}

TEST(SynthesizeSceneCommand, WritesImagesGroundTruthAndProjectIni) {
  TempDir dir;
  const std::string out = dir.File("scene");
  const SubprocessResult r = RunFrontEnd(
      dir,
      {"--output_path", out, "--SyntheticScene.num_views", "3", "--SyntheticScene.width", "48",
       "--SyntheticScene.height", "32", "--SyntheticScene.num_points", "300", "--SyntheticScene.image_format", "jpg"},
      "image.log");
  ASSERT_EQ(r.exit_code, 0) << r.Tail();
  EXPECT_EQ(ListFileNames(JoinPaths(out, "images")),
            (std::vector<std::string>{"view_000.jpg", "view_001.jpg", "view_002.jpg"}));
  const Reconstruction gt = ReadModelText(JoinPaths(out, "gt"));
  EXPECT_EQ(gt.NumImages(), 3u);
  EXPECT_EQ(gt.GetCamera(1).width, 48u);
  EXPECT_GT(gt.NumPoints3D(), 0u);
  const std::string ini = ReadTextFile(JoinPaths(out, "project.ini"));
  EXPECT_NE(ini.find("num_views=3"), std::string::npos) << ini;
  // The choices are written by name and read back: the same scene again from project.ini alone.
  EXPECT_NE(ini.find("scene_type=image\n"), std::string::npos) << ini;
  EXPECT_NE(ini.find("camera_path=ring\n"), std::string::npos) << ini;
  EXPECT_NE(ini.find("image_format=jpg\n"), std::string::npos) << ini;
  EXPECT_NE(ini.find("pair_config=AUTO\n"), std::string::npos) << ini;
  const std::string again = dir.File("again");
  const SubprocessResult r2 =
      RunFrontEnd(dir, {"--project_path", JoinPaths(out, "project.ini"), "--output_path", again}, "again.log");
  ASSERT_EQ(r2.exit_code, 0) << r2.Tail();
  EXPECT_EQ(ListFileNames(JoinPaths(again, "images")),
            (std::vector<std::string>{"view_000.jpg", "view_001.jpg", "view_002.jpg"}));
}

TEST(SynthesizeSceneCommand, WritesADatabaseScene) {
  TempDir dir;
  const std::string out = dir.File("db_scene");
  const SubprocessResult r =
      RunFrontEnd(dir,
                  {"--output_path", out, "--scene_type", "database", "--SyntheticDatabase.num_images", "12",
                   "--SyntheticDatabase.num_points", "1000", "--SyntheticDatabase.keep_probability", "0.5",
                   "--SyntheticDatabase.prior_focal_length", "1", "--SyntheticDatabase.pair_config", "CALIBRATED"},
                  "database.log");
  ASSERT_EQ(r.exit_code, 0) << r.Tail();
  Database database(JoinPaths(out, "database.db"), /*create=*/false);
  EXPECT_EQ(database.NumImages(), 12u);
  EXPECT_GT(database.NumVerifiedPairs(), 12u);
  EXPECT_TRUE(database.ReadCamera(1).has_prior_focal_length);
  const auto geometries = database.ReadTwoViewGeometries();
  ASSERT_FALSE(geometries.empty());
  EXPECT_EQ(geometries[0].second.config, TwoViewGeometryConfig::kCalibrated);
  EXPECT_EQ(ReadModelBinary(JoinPaths(out, "gt")).NumImages(), 12u);
}

TEST(SynthesizeSceneCommand, RejectsBadOptionsWithExitCodeOneAndWritesNothing) {
  TempDir dir;
  const std::string out = dir.File("bad");
  SubprocessResult r = RunFrontEnd(dir, {"--output_path", out, "--SyntheticScene.num_views", "1"}, "bad1.log");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(ReadTextFile(r.log_path).find("num_views"), std::string::npos) << r.Tail();
  EXPECT_FALSE(ExistsDir(JoinPaths(out, "images")));
  r = RunFrontEnd(dir, {"--output_path", out, "--SyntheticScene.no_such_option", "1"}, "bad2.log");
  EXPECT_EQ(r.exit_code, 1);
  r = RunFrontEnd(dir, {"--output_path", out, "--scene_type", "video"}, "bad3.log");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(ReadTextFile(r.log_path).find("--scene_type (command line): 'video' is not one of image | database"),
            std::string::npos)
      << r.Tail();
  r = RunFrontEnd(dir, {"--SyntheticScene.num_views", "3"}, "bad4.log");  // no --output_path
  EXPECT_EQ(r.exit_code, 1);
  r = RunFrontEnd(dir, {"-h"}, "help.log");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(ReadTextFile(r.log_path).find("SyntheticDatabase.epipolar_outlier_fraction"), std::string::npos);
}

}  // namespace
}  // namespace testing
}  // namespace salientgs
