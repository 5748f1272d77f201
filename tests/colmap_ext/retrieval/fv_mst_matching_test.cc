#include "colmap_ext/exe/fv_mst_matching_option_registration.h"
#include "colmap_ext/retrieval/fv_mst_matching.h"

#include <sys/stat.h>

#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/retrieval/collection_reader.h"
#include "colmap_ext/retrieval/pair_list.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "tests/colmap_ext/retrieval/synthetic_places.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

// A database with one camera and the synthetic images (keypoints on a grid).
void WriteSyntheticDatabase(const std::string& path, const testing::SyntheticPlaces& places,
                            const std::vector<int>& without_features = {}) {
  Database db(path, true);
  const camera_t camera_id = db.WriteCamera(Camera::Create(0, CameraModelId::kSimplePinhole, 500, 640, 480));
  // Ids deliberately not in name order (as COLMAP's extractor does).
  for (int i = static_cast<int>(places.names.size()) - 1; i >= 0; --i) {
    Image image;
    image.name = places.names[i];
    image.camera_id = camera_id;
    const image_t id = db.WriteImage(image);
    if (std::count(without_features.begin(), without_features.end(), i)) continue;
    FeatureKeypoints keypoints(places.descriptors[i].rows());
    for (size_t k = 0; k < keypoints.size(); ++k) {
      keypoints[k].x = 10.f + (k % 60) * 10.f;
      keypoints[k].y = 10.f + (k / 60) * 10.f;
    }
    db.WriteKeypoints(id, keypoints);
    db.WriteDescriptors(id, places.descriptors[i]);
  }
}

FvMstMatchingOptions SmallOptions() {
  FvMstMatchingOptions o;
  o.num_neighbors = 3;
  o.num_components = 8;
  o.descriptors_per_image = 150;
  o.max_training_descriptors = 4000;
  o.pairs_only = true;
  return o;
}

TEST(FvMstMatching, ReaderSortsByNameAndSamples) {
  testing::TempDir dir;
  const auto places = testing::MakeSyntheticPlaces(2, 3, 200);
  WriteSyntheticDatabase(dir.File("db.db"), places, {4});
  Database db(dir.File("db.db"), false);
  const ImageCollection c = ReadImageCollection(db, SmallOptions());
  ASSERT_EQ(c.NumImages(), 6u);
  EXPECT_EQ(c.names, places.names);  // names were written in reverse
  EXPECT_EQ(c.descriptors[0].rows(), 150);
  EXPECT_EQ(c.descriptors[4].rows(), 0);
}

TEST(FvMstMatching, PairsOnlyWritesAConnectedListAndLeavesTheDatabaseAlone) {
  testing::TempDir dir;
  const auto places = testing::MakeSyntheticPlaces(3, 5, 200);
  WriteSyntheticDatabase(dir.File("db.db"), places, {7});
  const FvMstMatchingSummary s = RunFvMstMatching(dir.File("db.db"), SmallOptions(), {});
  EXPECT_EQ(s.num_images, 15);
  EXPECT_EQ(s.num_images_without_features, 1);
  EXPECT_EQ(s.num_all_pairs, 105);
  EXPECT_EQ(s.selection.components_after, 1);
  EXPECT_FALSE(s.matched);
  EXPECT_EQ(s.pair_list_path, dir.File("fv_mst_pairs.txt"));
  const auto pairs = ReadPairList(s.pair_list_path);
  EXPECT_EQ(static_cast<int64_t>(pairs.size()), s.num_pairs);
  for (const auto& [a, b] : pairs) {
    EXPECT_NE(a, places.names[7]);
    EXPECT_NE(b, places.names[7]);
  }
  Database db(dir.File("db.db"), false);
  EXPECT_EQ(db.NumMatchedPairs(), 0u);
  EXPECT_NE(FormatFvMstSummary(s).find("pairs selected"), std::string::npos);
  // Same seed, same list.
  const std::string first = ReadTextFile(s.pair_list_path);
  RunFvMstMatching(dir.File("db.db"), SmallOptions(), {});
  EXPECT_EQ(ReadTextFile(s.pair_list_path), first);
}

TEST(FvMstMatching, BadInputGivesClearErrors) {
  testing::TempDir dir;
  // No database.
  EXPECT_THROW(RunFvMstMatching(dir.File("missing.db"), SmallOptions(), {}), Error);
  // Images without any descriptors.
  auto places = testing::MakeSyntheticPlaces(1, 3, 100);
  WriteSyntheticDatabase(dir.File("empty.db"), places, {0, 1, 2});
  try {
    RunFvMstMatching(dir.File("empty.db"), SmallOptions(), {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("feature_extractor"), std::string::npos) << e.what();
  }
  // Unwritable pair list folder.
  WriteSyntheticDatabase(dir.File("ok.db"), places);
  FvMstMatchingOptions o = SmallOptions();
  o.pair_list_path = dir.File("no/such/folder/pairs.txt");
  EXPECT_THROW(RunFvMstMatching(dir.File("ok.db"), o, {}), Error);
  // Invalid options.
  o = SmallOptions();
  o.num_neighbors = 0;
  EXPECT_THROW(RunFvMstMatching(dir.File("ok.db"), o, {}), Error);
  o = SmallOptions();
  o.num_components = 0;
  EXPECT_THROW(RunFvMstMatching(dir.File("ok.db"), o, {}), Error);
  o = SmallOptions();
  o.extra_edges_per_image = -1;
  EXPECT_THROW(RunFvMstMatching(dir.File("ok.db"), o, {}), Error);
}

TEST(FvMstMatching, OptionsParseFromTheCommandLine) {
  FvMstMatchingOptions o;
  OptionManager om("fv_mst_matcher");
  RegisterFvMstMatchingOptions(&om, &o);
  om.AddPassThroughSection("SiftMatching", "forwarded");
  EXPECT_EQ(o.extra_edges_per_image, 3);
  ASSERT_TRUE(om.Parse({"--FvMstMatching.num_neighbors", "7", "--FvMstMatching.pairs_only",
                        "1", "--SiftMatching.max_ratio", "0.7", "--FvMstMatching.extra_edges_per_image", "5"}));
  EXPECT_EQ(o.num_neighbors, 7);
  EXPECT_EQ(o.extra_edges_per_image, 5);
  EXPECT_TRUE(o.pairs_only);
  EXPECT_EQ(o.num_components, 64);
  EXPECT_EQ(om.PassThroughArgs("SiftMatching"), (std::vector<std::string>{"--SiftMatching.max_ratio", "0.7"}));
  EXPECT_EQ(o.descriptor_matcher, DescriptorMatcher::kSalientgs);
  EXPECT_FALSE(om.Parse({"--FvMstMatching.descriptor_matcher", "flann"}));
}

// A stand-in for COLMAP that records its command line, one argument per line.
class RecordingColmap {
 public:
  explicit RecordingColmap(const testing::TempDir& dir)
      : script_(dir.File("fake_colmap.sh")), args_(dir.File("colmap_args.txt")) {
    std::ofstream(script_) << "#!/bin/sh\nprintf '%s\\n' \"$@\" > '" << args_ << "'\n";
    chmod(script_.c_str(), 0755);
    const char* old = std::getenv("SALIENTGS_COLMAP_EXE");
    if (old) saved_ = old;
    had_ = old != nullptr;
    setenv("SALIENTGS_COLMAP_EXE", script_.c_str(), 1);
  }
  ~RecordingColmap() {
    if (had_) {
      setenv("SALIENTGS_COLMAP_EXE", saved_.c_str(), 1);
    } else {
      unsetenv("SALIENTGS_COLMAP_EXE");
    }
  }
  std::vector<std::string> Args() const {
    std::vector<std::string> lines = Split(ReadTextFile(args_), "\n");
    while (!lines.empty() && lines.back().empty()) lines.pop_back();
    return lines;
  }
  // The values that follow `key` in the last command line.
  std::vector<std::string> ValuesOf(const std::string& key) const {
    const auto args = Args();
    std::vector<std::string> values;
    for (size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == key) values.push_back(args[i + 1]);
    return values;
  }

 private:
  std::string script_, args_, saved_;
  bool had_ = false;
};

// Guided matching is COLMAP's (off unless asked for, as in COLMAP); asked for,
// it reaches COLMAP's verification and our matcher still matches the pairs.
TEST(FvMstMatching, GuidedMatchingReachesColmapsVerificationWithOurMatcher) {
  testing::TempDir dir;
  const auto places = testing::MakeSyntheticPlaces(2, 3, 120);
  FvMstMatchingOptions o = SmallOptions();
  o.pairs_only = false;
  const RecordingColmap colmap(dir);
  for (const std::string guided : {"", "0", "1"}) {
    const std::string path = dir.File("db" + guided + ".db");
    WriteSyntheticDatabase(path, places);
    std::vector<std::string> args = {"--SiftMatching.max_ratio", "0.75"};
    if (!guided.empty()) args.insert(args.end(), {"--SiftMatching.guided_matching", guided});
    const FvMstMatchingSummary s = RunFvMstMatching(path, o, args);
    const auto argv = colmap.Args();
    ASSERT_FALSE(argv.empty());
    EXPECT_EQ(argv[0], "matches_importer");
    EXPECT_EQ(colmap.ValuesOf("--match_type"), std::vector<std::string>{"pairs"});
    EXPECT_EQ(colmap.ValuesOf("--SiftMatching.guided_matching"),
              guided.empty() ? std::vector<std::string>{} : std::vector<std::string>{guided});
    EXPECT_EQ(colmap.ValuesOf("--SiftMatching.max_ratio"), std::vector<std::string>{"0.75"});
    EXPECT_EQ(colmap.ValuesOf("--SiftMatching.use_gpu"), std::vector<std::string>{"0"});
    EXPECT_EQ(s.guided_matching, guided == "1");
    EXPECT_NE(FormatFvMstSummary(s).find(guided == "1" ? "guided matching:      on" : "guided matching:      off"),
              std::string::npos);
    // Our matcher still matched every pair; COLMAP only verifies (and re-matches guided).
    EXPECT_EQ(s.descriptor_matcher.rfind("salientgs", 0), 0u) << s.descriptor_matcher;
    Database db(path, false);
    EXPECT_EQ(static_cast<int64_t>(db.NumMatchedPairs()), s.num_pairs);
  }
}

TEST(FvMstMatching, ColmapMatchesAndVerifiesTheSelectedPairs) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  // Random synthetic descriptors have no geometry: COLMAP runs and stores every
  // pair, verification finds nothing; the point is the round trip.
  const auto places = testing::MakeSyntheticPlaces(2, 3, 120);
  WriteSyntheticDatabase(dir.File("db.db"), places);
  FvMstMatchingOptions o = SmallOptions();
  o.pairs_only = false;
  const FvMstMatchingSummary s = RunFvMstMatching(dir.File("db.db"), o, {"--SiftMatching.num_threads", "1"});
  EXPECT_TRUE(s.matched);
  EXPECT_EQ(s.descriptor_matcher.rfind("salientgs", 0), 0u) << s.descriptor_matcher;
  EXPECT_LE(s.num_verified_pairs, s.num_pairs);
  {
    // Our raw matches for every selected pair, COLMAP's verification of each.
    Database db(dir.File("db.db"), false);
    EXPECT_EQ(static_cast<int64_t>(db.NumMatchedPairs()), s.num_pairs);
    EXPECT_EQ(static_cast<int64_t>(db.ReadTwoViewGeometryNumInliers().size()), s.num_pairs);
  }
  // Guided matching keeps our matcher; COLMAP's matcher on request.
  EXPECT_FALSE(s.guided_matching);
  for (const std::string matcher : {"salientgs", "colmap"}) {
    for (const bool guided : {false, true}) {
      const std::string path = dir.File(matcher + (guided ? "_guided.db" : ".db"));
      WriteSyntheticDatabase(path, places);
      FvMstMatchingOptions c = o;
      ASSERT_TRUE(EnumFromName(matcher, &c.descriptor_matcher)) << matcher;
      const FvMstMatchingSummary sc = RunFvMstMatching(
          path, c, {"--SiftMatching.num_threads", "1", "--SiftMatching.guided_matching", guided ? "1" : "0"});
      EXPECT_EQ(sc.descriptor_matcher.rfind(matcher, 0), 0u) << sc.descriptor_matcher;
      EXPECT_EQ(sc.guided_matching, guided);
      EXPECT_EQ(sc.num_pairs, s.num_pairs);
      Database db(path, false);
      EXPECT_EQ(static_cast<int64_t>(db.ReadTwoViewGeometryNumInliers().size()), s.num_pairs);
    }
  }
  // A COLMAP failure (bad forwarded option) is an error, not a crash.
  EXPECT_THROW(RunFvMstMatching(dir.File("db.db"), o, {"--SiftMatching.no_such_option", "1"}), Error);
}

}  // namespace
}  // namespace salientgs
