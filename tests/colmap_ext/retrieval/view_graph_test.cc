#include "colmap_ext/retrieval/view_graph.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

double TotalWeight(const std::vector<SimilarityEdge>& edges) {
  double w = 0;
  for (const auto& e : edges) w += e.similarity;
  return w;
}

TEST(ViewGraph, SymmetrizeKeepsOneEdgePerPairWithTheMaxSimilarity) {
  std::vector<std::vector<Neighbor>> nb(3);
  nb[0] = {{1, 0.9f}, {2, 0.5f}};
  nb[1] = {{0, 0.8f}};
  nb[2] = {};
  const auto edges = SymmetrizeNeighbors(nb);
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_EQ(edges[0].image1, 0);
  EXPECT_EQ(edges[0].image2, 1);
  EXPECT_FLOAT_EQ(edges[0].similarity, 0.9f);
  EXPECT_EQ(edges[1].image2, 2);
}

TEST(ViewGraph, ComponentsAndEmptyGraph) {
  std::vector<int> labels;
  EXPECT_EQ(ConnectedComponents(0, {}, &labels), 0);
  EXPECT_EQ(ConnectedComponents(4, {}, &labels), 4);
  EXPECT_EQ(ConnectedComponents(5, {{0, 3, 1.f}, {1, 4, 1.f}}, &labels), 3);
  EXPECT_EQ(labels, (std::vector<int>{0, 1, 2, 0, 1}));
  EXPECT_TRUE(MaximumSpanningForest(3, {}).empty());
}

TEST(ViewGraph, MaximumSpanningTreeMatchesBruteForce) {
  // All spanning trees of K4 with random weights: the chosen tree is the heaviest.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<SimilarityEdge> edges;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) edges.push_back({a, b, u(rng)});
  const auto tree = MaximumSpanningForest(4, edges);
  ASSERT_EQ(tree.size(), 3u);
  double best = -1;
  for (int mask = 0; mask < 64; ++mask) {
    if (__builtin_popcount(mask) != 3) continue;
    std::vector<SimilarityEdge> subset;
    for (int e = 0; e < 6; ++e)
      if (mask & (1 << e)) subset.push_back(edges[e]);
    std::vector<int> labels;
    if (ConnectedComponents(4, subset, &labels) == 1) best = std::max(best, TotalWeight(subset));
  }
  EXPECT_NEAR(TotalWeight(tree), best, 1e-6);
}

TEST(ViewGraph, TwoFarClustersAreBridgedByTheirMostSimilarPair) {
  // Cluster A near e0, cluster B near e1; images 2 (A) and 5 (B) lean towards each other.
  FisherVectors x = FisherVectors::Zero(6, 3);
  x.row(0) << 1, 0, 0.1f;
  x.row(1) << 1, 0.05f, 0;
  x.row(2) << 1, 0.4f, 0;
  x.row(3) << 0, 1, 0.1f;
  x.row(4) << 0.05f, 1, 0;
  x.row(5) << 0.4f, 1, 0;
  x.rowwise().normalize();
  std::vector<SimilarityEdge> knn;
  for (int a = 0; a < 6; ++a)
    for (int b = a + 1; b < 6; ++b)
      if ((a < 3) == (b < 3)) knn.push_back({a, b, x.row(a).dot(x.row(b))});
  std::vector<int> labels;
  ASSERT_EQ(ConnectedComponents(6, knn, &labels), 2);
  const auto bridges = BridgeComponents(x, knn);
  ASSERT_EQ(bridges.size(), 1u);
  EXPECT_EQ(bridges[0].image1, 2);
  EXPECT_EQ(bridges[0].image2, 5);
  auto all = knn;
  all.insert(all.end(), bridges.begin(), bridges.end());
  const auto tree = MaximumSpanningForest(6, all);
  EXPECT_EQ(tree.size(), 5u);
  EXPECT_EQ(ConnectedComponents(6, tree, &labels), 1);
  EXPECT_TRUE(BridgeComponents(x, all).empty());
}

TEST(ViewGraph, ManySingletonsEndConnected) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  FisherVectors x(40, 16);
  for (int i = 0; i < x.size(); ++i) x.data()[i] = g(rng);
  x.rowwise().normalize();
  const auto bridges = BridgeComponents(x, {});
  EXPECT_EQ(bridges.size(), 39u);  // Boruvka on singletons: a spanning tree
  std::vector<int> labels;
  EXPECT_EQ(ConnectedComponents(40, bridges, &labels), 1);
}

// A hand-made similarity graph, worked through by hand with one extra edge per
// image, images in index order:
//   0: 0-1 is selected (skipped, not counted), takes 0-2 (0.8).
//   1: 1-0 selected, takes 1-2 (0.85).
//   2: 2-1 and 2-0 were just taken by images 1 and 0, takes its third, 2-4 (0.4).
//   3: 3-4 selected, takes 3-0 (0.7).
//   4: 4-3 selected, takes 4-0 (0.6); 1-3 (0.5) is nobody's strongest free edge.
const std::vector<SimilarityEdge> kCandidates = {{0, 1, 0.9f}, {0, 2, 0.8f}, {0, 3, 0.7f}, {0, 4, 0.6f},
                                                 {1, 2, 0.85f}, {1, 3, 0.5f}, {2, 4, 0.4f}, {3, 4, 0.75f}};

std::vector<std::pair<int, int>> Keys(const std::vector<SimilarityEdge>& edges) {
  std::vector<std::pair<int, int>> keys;
  for (const auto& e : edges) keys.emplace_back(e.image1, e.image2);
  return keys;
}

TEST(ViewGraph, ExtraEdgesTakeEachImagesStrongestFreeCandidatesInImageOrder) {
  // The selection as the caller has it: one pair given larger index first.
  const std::vector<SimilarityEdge> selected = {{0, 1, 0.9f}, {4, 3, 0.75f}};
  const auto extra = StrongestExtraEdgesPerImage(5, kCandidates, selected, 1);
  EXPECT_EQ(Keys(extra), (std::vector<std::pair<int, int>>{{0, 2}, {0, 3}, {0, 4}, {1, 2}, {2, 4}}));
  ASSERT_EQ(extra.size(), 5u);
  EXPECT_FLOAT_EQ(extra[0].similarity, 0.8f);
  EXPECT_FLOAT_EQ(extra[3].similarity, 0.85f);
  EXPECT_FLOAT_EQ(extra[4].similarity, 0.4f);
}

TEST(ViewGraph, ExtraEdgesStopAtTheQuotaOrWhenCandidatesRunOut) {
  const std::vector<SimilarityEdge> selected = {{0, 1, 0.9f}, {3, 4, 0.75f}};
  // Two per image: 0 takes 0-2, 0-3; 1 takes 1-2, 1-3; 2 has only 2-4 left;
  // 3 finds nothing free, 4 only 4-0. Every free candidate ends up selected.
  EXPECT_EQ(Keys(StrongestExtraEdgesPerImage(5, kCandidates, selected, 2)),
            (std::vector<std::pair<int, int>>{{0, 2}, {0, 3}, {0, 4}, {1, 2}, {1, 3}, {2, 4}}));
  EXPECT_TRUE(StrongestExtraEdgesPerImage(5, kCandidates, selected, 0).empty());
  // Nothing free: the selected pairs are never returned.
  EXPECT_TRUE(StrongestExtraEdgesPerImage(5, kCandidates, kCandidates, 3).empty());
  EXPECT_THROW(StrongestExtraEdgesPerImage(5, kCandidates, selected, -1), Error);
  EXPECT_THROW(StrongestExtraEdgesPerImage(4, kCandidates, selected, 1), Error);  // image 4 out of range
}

TEST(ViewGraph, ExtraEdgeTiesGoToTheSmallerImage) {
  const std::vector<SimilarityEdge> candidates = {{0, 3, 0.5f}, {0, 2, 0.5f}, {0, 1, 0.5f}};
  // Image 0 takes 0-1 (tie broken by index); image 1 has nothing left, images
  // 2 and 3 take their only candidates.
  EXPECT_EQ(Keys(StrongestExtraEdgesPerImage(4, candidates, {}, 1)),
            (std::vector<std::pair<int, int>>{{0, 1}, {0, 2}, {0, 3}}));
  // 0-1 already selected: image 0 moves on to 0-2, which leaves image 2 nothing.
  EXPECT_EQ(Keys(StrongestExtraEdgesPerImage(4, candidates, {{0, 1, 0.5f}}, 1)),
            (std::vector<std::pair<int, int>>{{0, 2}, {0, 3}}));
}

}  // namespace
}  // namespace salientgs
