#include "colmap_ext/matching/pair_matching.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/util/logging.h"
#include "tests/colmap_ext/matching/random_descriptors.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

// Image k's descriptors: 40 shared "scene" rows (perturbed per image, in a
// per-image order) plus 20 rows of its own.
FeatureDescriptors ImageDescriptors(int k) {
  std::mt19937 scene_rng(7), own_rng(100 + k);
  const FeatureDescriptors scene = testing::RandomSiftDescriptors(40, &scene_rng);
  FeatureDescriptors d(60, 128);
  for (int i = 0; i < 40; ++i) testing::PerturbRow(&scene(i, 0), 3, &own_rng, &d((i * 7 + k * 3) % 40, 0));
  d.bottomRows(20) = testing::RandomSiftDescriptors(20, &own_rng);
  return d;
}

std::vector<image_t> WriteDatabase(Database* db, int num_images, int without_descriptors = -1) {
  const camera_t camera = db->WriteCamera(Camera::Create(0, CameraModelId::kSimplePinhole, 500, 640, 480));
  std::vector<image_t> ids;
  for (int k = 0; k < num_images; ++k) {
    Image image;
    image.name = "image" + std::to_string(k) + ".jpg";
    image.camera_id = camera;
    ids.push_back(db->WriteImage(image));
    db->WriteKeypoints(ids.back(), FeatureKeypoints(60));
    if (k != without_descriptors) db->WriteDescriptors(ids.back(), ImageDescriptors(k));
  }
  return ids;
}

TEST(PairMatching, WritesEachPairsMatchesAsColmapStoresThem) {
  testing::TempDir dir;
  Database db(dir.File("db.db"), true);
  const std::vector<image_t> ids = WriteDatabase(&db, 4, /*without_descriptors=*/3);
  // (2, 0): the first image has the larger id, as a pair list may order it.
  const std::vector<std::pair<image_t, image_t>> pairs = {{ids[0], ids[1]}, {ids[2], ids[0]}, {ids[1], ids[3]}};
  const PairMatchingSummary s = MatchImagePairs(&db, pairs, SiftMatchingOptions());
  EXPECT_EQ(s.num_pairs_matched, 3);
  EXPECT_EQ(s.num_pairs_skipped, 0);
  EXPECT_EQ(db.NumMatchedPairs(), 3u);
  size_t total = 0;
  for (const auto& [a, b] : pairs) {
    auto descriptors = [&](image_t id) {
      return db.ExistsDescriptors(id) ? MatchingDescriptors(db.ReadDescriptors(id)) : MatchingDescriptors();
    };
    const FeatureMatches expected = MatchSiftDescriptors(descriptors(a), descriptors(b), SiftMatchingOptions());
    const FeatureMatches stored = db.ReadMatches(a, b);
    ASSERT_EQ(stored.size(), expected.size());
    for (size_t k = 0; k < stored.size(); ++k) {
      EXPECT_EQ(stored[k].point2D_idx1, expected[k].point2D_idx1);
      EXPECT_EQ(stored[k].point2D_idx2, expected[k].point2D_idx2);
    }
    total += stored.size();
  }
  EXPECT_EQ(s.num_matches, total);
  // The shared rows match (40 per pair), the image without descriptors has none.
  EXPECT_GE(db.ReadMatches(ids[0], ids[1]).size(), 35u);
  EXPECT_TRUE(db.ReadMatches(ids[1], ids[3]).empty());
  // Already matched pairs are kept, not redone.
  const PairMatchingSummary again = MatchImagePairs(&db, {{ids[1], ids[0]}, {ids[1], ids[2]}}, SiftMatchingOptions());
  EXPECT_EQ(again.num_pairs_skipped, 1);
  EXPECT_EQ(again.num_pairs_matched, 1);
  EXPECT_EQ(db.NumMatchedPairs(), 4u);
}

TEST(PairMatching, BadPairsAreErrors) {
  testing::TempDir dir;
  Database db(dir.File("db.db"), true);
  const std::vector<image_t> ids = WriteDatabase(&db, 2);
  EXPECT_THROW(MatchImagePairs(&db, {{ids[0], 999}}, SiftMatchingOptions()), Error);
  EXPECT_THROW(MatchImagePairs(&db, {{ids[0], ids[0]}}, SiftMatchingOptions()), Error);
  EXPECT_EQ(db.NumMatchedPairs(), 0u);
}

}  // namespace
}  // namespace salientgs
