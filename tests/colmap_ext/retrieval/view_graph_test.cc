#include "colmap_ext/retrieval/view_graph.h"

#include <gtest/gtest.h>

#include <random>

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

}  // namespace
}  // namespace salientgs
