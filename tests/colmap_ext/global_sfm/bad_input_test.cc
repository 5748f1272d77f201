// Bad input: clear errors (salientgs::Error), a non-zero exit from the command
// and an untouched output folder; configs the reference aborts on are handled.
#include <gtest/gtest.h>

#include "colmap_ext/exe/commands.h"
#include "colmap_ext/exe/pipeline_report.h"
#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/synthetic/synthetic_database.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

// A database with `num_images` images of one camera, 50 keypoints each, no pairs.
void WriteImagesOnly(const std::string& path, int num_images) {
  Database db(path);
  const camera_t camera_id = db.WriteCamera(Camera::Create(1, CameraModelId::kSimpleRadial, 1200, 1000, 750));
  for (int i = 0; i < num_images; ++i) {
    Image image;
    image.name = "img" + std::to_string(i) + ".jpg";
    image.camera_id = camera_id;
    const image_t id = db.WriteImage(image);
    FeatureKeypoints keypoints(50);
    for (int k = 0; k < 50; ++k) keypoints[k].x = keypoints[k].y = 10.0f * k + 5;
    db.WriteKeypoints(id, keypoints);
  }
}

void ExpectErrorContaining(const std::string& db, const std::string& text) {
  try {
    RunFirstOrderMapping(db, FirstOrderMapperOptions());
    FAIL() << "expected an error containing '" << text << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(FirstOrderMapperBadInput, NoVerifiedPairs) {
  testing::TempDir dir;
  WriteImagesOnly(dir.File("db.db"), 5);
  ExpectErrorContaining(dir.File("db.db"), "no usable verified image pairs");
}

TEST(FirstOrderMapperBadInput, SingleImage) {
  testing::TempDir dir;
  WriteImagesOnly(dir.File("db.db"), 1);
  ExpectErrorContaining(dir.File("db.db"), "fewer than two images");
}

TEST(FirstOrderMapperBadInput, OnlyDegeneratePairs) {
  testing::TempDir dir;
  WriteImagesOnly(dir.File("db.db"), 3);
  Database db(dir.File("db.db"));
  TwoViewGeometry geometry;
  geometry.config = TwoViewGeometryConfig::kDegenerate;
  for (int k = 0; k < 40; ++k) geometry.inlier_matches.push_back({static_cast<point2D_t>(k), static_cast<point2D_t>(k)});
  db.WriteTwoViewGeometry(1, 2, geometry);
  geometry.config = TwoViewGeometryConfig::kWatermark;
  db.WriteTwoViewGeometry(2, 3, geometry);
  db.Close();
  ExpectErrorContaining(dir.File("db.db"), "no usable verified image pairs");
}

TEST(FirstOrderMapperBadInput, MissingDatabaseFailsAndLeavesOutputUntouched) {
  testing::TempDir dir;
  const std::string output = dir.File("sparse");
  std::vector<std::string> args = {"first_order_mapper", "--database_path", dir.File("missing.db"), "--output_path",
                                   output};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  EXPECT_NE(RunFirstOrderMapper(static_cast<int>(argv.size()), argv.data()), 0);
  EXPECT_FALSE(ExistsDir(output));
}

TEST(FirstOrderMapperBadInput, InvalidOptionIsRejected) {
  testing::TempDir dir;
  std::vector<std::string> args = {"first_order_mapper", "--database_path", dir.File("db.db"), "--output_path",
                                   dir.File("sparse"), "--FirstOrderMapper.min_fov", "170"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  EXPECT_NE(RunFirstOrderMapper(static_cast<int>(argv.size()), argv.data()), 0);
  EXPECT_FALSE(ExistsDir(dir.File("sparse")));
}

TEST(FirstOrderMapperBadInput, MultipleAndPlanarConfigsAreUsedNotFatal) {
  testing::TempDir dir;
  SyntheticDatabaseOptions options;
  options.num_images = 24;
  options.num_points = 2000;
  options.keep_probability = 0.3;
  SynthesizeDatabaseFiles(options, dir.File("db.db"), "");
  {
    // Relabel every third pair MULTIPLE (F kept) and one pair PLANAR without a usable H.
    Database db(dir.File("db.db"));
    int k = 0;
    for (auto& [pair_id, geometry] : db.ReadTwoViewGeometries()) {
      const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
      if (k % 3 == 0) geometry.config = TwoViewGeometryConfig::kMultiple;
      if (k == 1) geometry.config = TwoViewGeometryConfig::kPlanar;
      db.DeleteTwoViewGeometry(id1, id2);
      db.WriteTwoViewGeometry(id1, id2, geometry);
      ++k;
    }
  }
  const Reconstruction model = RunFirstOrderMapping(dir.File("db.db"), FirstOrderMapperOptions());
  EXPECT_EQ(model.NumImages(), 24u);
}

int RunMapperCommand(std::vector<std::string> args) {
  args.insert(args.begin(), "first_order_mapper");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return RunFirstOrderMapper(static_cast<int>(argv.size()), argv.data());
}

// A suspect model is written with its reasons beside it (salientgs shows them
// in its summary and report); with strict it is an error and nothing is written.
TEST(FirstOrderMapperBadInput, SuspectModelWarnsAndStrictFails) {
  testing::TempDir dir;
  SyntheticDatabaseOptions options;
  options.num_images = 24;
  options.num_points = 2000;
  SynthesizeDatabaseFiles(options, dir.File("db.db"), "");
  const std::string sparse = dir.File("sparse");
  // The scene's true FOV (about 58 deg) is outside this "plausible" range.
  const std::vector<std::string> suspect = {"--database_path", dir.File("db.db"), "--output_path", sparse,
                                            "--FirstOrderMapper.suspect_max_fov", "40"};
  ASSERT_EQ(RunMapperCommand(suspect), 0);
  const std::vector<std::string> reasons = ReadSuspectReasons(sparse);
  ASSERT_EQ(reasons.size(), 1u);
  EXPECT_NE(reasons[0].find("implausible horizontal FOV"), std::string::npos) << reasons[0];
  EXPECT_NE(SummarizeModels(sparse, 24).find("SUSPECT MODEL"), std::string::npos);
  // A run that is not suspect removes the earlier warning.
  ASSERT_EQ(RunMapperCommand({"--database_path", dir.File("db.db"), "--output_path", sparse}), 0);
  EXPECT_TRUE(ReadSuspectReasons(sparse).empty());
  EXPECT_EQ(SummarizeModels(sparse, 24).find("SUSPECT"), std::string::npos);
  std::vector<std::string> strict = suspect;
  strict[3] = dir.File("strict");
  strict.insert(strict.end(), {"--FirstOrderMapper.strict", "1"});
  EXPECT_NE(RunMapperCommand(strict), 0);
  EXPECT_FALSE(ExistsDir(dir.File("strict")) && ExistsFile(JoinPaths(dir.File("strict"), "0/cameras.bin")));
}

// Two views with plenty of parallax: the message says why direction-only translation averaging
// cannot place them, not "pure rotation or too little parallax".
TEST(FirstOrderMapperBadInput, TwoViewsSayWhyTheyCannotBePlaced) {
  testing::TempDir dir;
  SyntheticDatabaseOptions options;
  options.num_images = 2;
  options.num_points = 2000;
  options.keep_probability = 0.6;
  SynthesizeDatabaseFiles(options, dir.File("db.db"), "");
  try {
    RunFirstOrderMapping(dir.File("db.db"), FirstOrderMapperOptions());
    ADD_FAILURE() << "a two-view scene was reconstructed (then this test should check the model)";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cannot place an image seen in one pair only"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("pure rotation"), std::string::npos) << msg;
  }
}

TEST(FirstOrderMapperBadInput, DisconnectedGraphKeepsLargestComponent) {
  testing::TempDir dir;
  SyntheticDatabaseOptions options;
  options.num_images = 30;
  options.num_points = 3000;
  options.keep_probability = 0.3;
  SynthesizeDatabaseFiles(options, dir.File("db.db"), "");
  {
    // Cut images 1-8 off from the rest.
    Database db(dir.File("db.db"));
    for (auto& [pair_id, geometry] : db.ReadTwoViewGeometries()) {
      const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
      if ((id1 <= 8) != (id2 <= 8)) db.DeleteTwoViewGeometry(id1, id2);
    }
  }
  const Reconstruction model = RunFirstOrderMapping(dir.File("db.db"), FirstOrderMapperOptions());
  EXPECT_EQ(model.NumImages(), 22u);
}

}  // namespace
}  // namespace salientgs
