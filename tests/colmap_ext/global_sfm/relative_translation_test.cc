#include "colmap_ext/global_sfm/relative_translation.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/synthetic/synthetic_database.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

// The mapper's stages 1-5 on a synthetic database whose images all see each
// other (every pair verified).
struct TrackedGraph {
  ViewGraph graph;
  std::vector<std::vector<Eigen::Vector3d>> bearings;
};

TrackedGraph MakeTrackedGraph() {
  testing::TempDir dir;
  SyntheticDatabaseOptions scene_options;
  scene_options.num_images = 30;
  scene_options.num_points = 2000;
  SynthesizeDatabaseFiles(scene_options, dir.File("database.db"), "");
  const FirstOrderMapperOptions options;
  TrackedGraph t;
  t.graph = ReadViewGraph(dir.File("database.db"), options.read, nullptr);
  EstimateDistortionAndRefit(options.intrinsics, &t.graph);
  EstimateFocalLengths(options.intrinsics, &t.graph);
  t.bearings = ComputeBearings(t.graph);
  EstimateRelativePoses(options.relative_pose, t.bearings, &t.graph);
  EXPECT_TRUE(AverageRotations(options.rotation_averaging, &t.graph, nullptr));
  BuildTracks(options.tracks, &t.graph, nullptr);
  return t;
}

// Only each image's k pairs with most active matches get a translation.
TEST(RelativeTranslations, OnlyTheStrongestPairsPerImage) {
  const TrackedGraph input = MakeTrackedGraph();
  const int n = static_cast<int>(input.graph.images.size());
  const int k = 4;
  // Per image, the k-th largest active count of its pairs (before the stage).
  std::vector<std::vector<size_t>> counts(n);
  for (const ImagePair& pair : input.graph.pairs) {
    const auto active = static_cast<size_t>(std::count(pair.match_active.begin(), pair.match_active.end(), 1));
    counts[pair.image_idx1].push_back(active);
    counts[pair.image_idx2].push_back(active);
  }
  std::vector<size_t> kth(n, 0);
  for (int i = 0; i < n; ++i) {
    std::sort(counts[i].rbegin(), counts[i].rend());
    if (!counts[i].empty()) kth[i] = counts[i][std::min<size_t>(k, counts[i].size()) - 1];
  }
  RelativeTranslationOptions options;
  options.max_num_pairs_per_image = k;
  options.min_num_valid_pairs_per_image = 0;  // no fallback
  ViewGraph selected = input.graph;
  EstimateRelativeTranslations(options, input.bearings, &selected, nullptr);
  int num_valid = 0;
  for (size_t p = 0; p < selected.pairs.size(); ++p) {
    if (!selected.pairs[p].valid_translation) continue;
    ++num_valid;
    const ImagePair& before = input.graph.pairs[p];
    const auto active = static_cast<size_t>(std::count(before.match_active.begin(), before.match_active.end(), 1));
    EXPECT_TRUE(active >= kth[before.image_idx1] || active >= kth[before.image_idx2]) << "pair " << p;
  }
  EXPECT_GT(num_valid, n / 2);
  EXPECT_LE(num_valid, k * n);
  // All pairs (0): many more valid translations.
  options.max_num_pairs_per_image = 0;
  ViewGraph all = input.graph;
  EstimateRelativeTranslations(options, input.bearings, &all, nullptr);
  int num_valid_all = 0;
  for (const ImagePair& pair : all.pairs) num_valid_all += pair.valid_translation ? 1 : 0;
  EXPECT_GT(num_valid_all, 2 * num_valid);
}

// An image with fewer valid pairs among its strongest than
// min_num_valid_pairs_per_image gets its other pairs estimated too.
TEST(RelativeTranslations, ImagesWithFewValidPairsGetTheRest) {
  const TrackedGraph input = MakeTrackedGraph();
  const int n = static_cast<int>(input.graph.images.size());
  RelativeTranslationOptions options;
  options.max_num_pairs_per_image = 1;
  options.min_num_valid_pairs_per_image = 3;
  ViewGraph graph = input.graph;
  RelativeTranslationSummary summary;
  EstimateRelativeTranslations(options, input.bearings, &graph, &summary);
  EXPECT_GT(summary.num_fallback_pairs, 0);
  std::vector<int> num_valid(n, 0);
  for (const ImagePair& pair : graph.pairs) {
    if (!pair.valid_translation) continue;
    ++num_valid[pair.image_idx1];
    ++num_valid[pair.image_idx2];
  }
  for (int i = 0; i < n; ++i) EXPECT_GE(num_valid[i], options.min_num_valid_pairs_per_image) << "image " << i;
}

}  // namespace
}  // namespace salientgs
