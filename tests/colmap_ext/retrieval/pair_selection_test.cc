#include "colmap_ext/retrieval/pair_selection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <set>

namespace salientgs {
namespace {

FisherVectors RandomUnitVectors(int n, int dims, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  FisherVectors x(n, dims);
  for (int i = 0; i < x.size(); ++i) x.data()[i] = g(rng);
  x.rowwise().normalize();
  return x;
}

// Image i's `depth` most similar other images, by brute force.
std::vector<int> Nearest(const FisherVectors& x, int i, int depth) {
  std::vector<int> others;
  for (int j = 0; j < x.rows(); ++j)
    if (j != i) others.push_back(j);
  std::stable_sort(others.begin(), others.end(),
                   [&](int a, int b) { return x.row(i).dot(x.row(a)) > x.row(i).dot(x.row(b)); });
  others.resize(depth);
  return others;
}

std::map<std::pair<int, int>, uint8_t> BySource(const std::vector<SelectedPair>& pairs) {
  std::map<std::pair<int, int>, uint8_t> m;
  for (const auto& p : pairs) m[{p.image1, p.image2}] = p.sources;
  return m;
}

TEST(PairSelection, ExtraEdgesComeOnTopOfAnUnchangedKnnAndTreeSelection) {
  const int n = 30, k = 2, extra = 3;
  const FisherVectors x = RandomUnitVectors(n, 12, 5);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  PairSelectionOptions options;
  options.knn.num_neighbors = k;
  PairSelectionStats base_stats, stats;
  const auto base = BySource(SelectImagePairs(x, order, options, &base_stats));
  EXPECT_EQ(base_stats.num_extra_pairs, 0);
  options.extra_edges_per_image = extra;
  const auto with_extra = BySource(SelectImagePairs(x, order, options, &stats));

  // The k-NN pairs and the spanning tree do not change.
  EXPECT_EQ(stats.num_knn_pairs, base_stats.num_knn_pairs);
  EXPECT_EQ(stats.num_tree_edges, base_stats.num_tree_edges);
  for (const auto& [key, sources] : base) EXPECT_EQ(with_extra.at(key), sources);
  // Everything new is an extra edge, counted, from the k + extra deep search,
  // and no image gains more than `extra` of them through its own ranking.
  int num_extra = 0;
  std::vector<std::set<int>> deep(n);
  for (int i = 0; i < n; ++i) {
    const auto nb = Nearest(x, i, k + extra);
    deep[i] = std::set<int>(nb.begin(), nb.end());
  }
  for (const auto& [key, sources] : with_extra) {
    if (base.count(key)) continue;
    EXPECT_EQ(sources, kPairFromExtraEdge);
    const auto [a, b] = key;
    EXPECT_TRUE(deep[a].count(b) || deep[b].count(a)) << a << "-" << b;
    ++num_extra;
  }
  EXPECT_EQ(num_extra, stats.num_extra_pairs);
  EXPECT_GT(num_extra, 0);
  EXPECT_LE(num_extra, n * extra);
  // Each image's own next-best images (ranks k+1..k+extra) end up selected:
  // either already paired, or taken by one of the two endpoints.
  for (int i = 0; i < n; ++i) {
    for (int j : Nearest(x, i, k + extra)) {
      EXPECT_TRUE(with_extra.count({std::min(i, j), std::max(i, j)})) << i << "-" << j;
    }
  }
  EXPECT_EQ(stats.components_after, 1);
}

}  // namespace
}  // namespace salientgs
