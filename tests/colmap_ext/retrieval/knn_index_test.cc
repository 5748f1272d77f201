#include "colmap_ext/retrieval/knn_index.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

namespace salientgs {
namespace {

// Unit rows in `clusters` tight groups.
FisherVectors ClusteredVectors(int n, int dims, int clusters, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  FisherVectors centres(clusters, dims);
  for (int i = 0; i < centres.size(); ++i) centres.data()[i] = g(rng);
  FisherVectors x(n, dims);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < dims; ++c) x(r, c) = centres(r % clusters, c) + 0.3f * g(rng);
    x.row(r).normalize();
  }
  return x;
}

TEST(KnnIndex, ExactNeighboursExcludeSelfAndAreSorted) {
  const FisherVectors x = ClusteredVectors(60, 32, 6, 1);
  KnnSearchOptions options;
  options.num_neighbors = 5;
  const KnnSearchResult r = FindNearestNeighbors(x, options);
  EXPECT_TRUE(r.exact);
  ASSERT_EQ(r.neighbors.size(), 60u);
  for (int i = 0; i < 60; ++i) {
    ASSERT_EQ(r.neighbors[i].size(), 5u);
    for (size_t j = 0; j < 5; ++j) {
      const Neighbor& nb = r.neighbors[i][j];
      EXPECT_NE(nb.index, i);
      EXPECT_EQ(nb.index % 6, i % 6) << "neighbours come from the same cluster";
      EXPECT_NEAR(nb.similarity, x.row(i).dot(x.row(nb.index)), 1e-4);
      if (j > 0) EXPECT_GE(r.neighbors[i][j - 1].similarity, nb.similarity);
    }
  }
}

TEST(KnnIndex, SmallCollections) {
  KnnSearchOptions options;
  options.num_neighbors = 20;
  const KnnSearchResult one = FindNearestNeighbors(ClusteredVectors(1, 8, 1, 2), options);
  EXPECT_TRUE(one.neighbors[0].empty());
  const KnnSearchResult two = FindNearestNeighbors(ClusteredVectors(2, 8, 1, 2), options);
  ASSERT_EQ(two.neighbors[0].size(), 1u);
  EXPECT_EQ(two.neighbors[0][0].index, 1);
  EXPECT_EQ(two.neighbors[1][0].index, 0);
  // k >= N: everyone else.
  const KnnSearchResult few = FindNearestNeighbors(ClusteredVectors(7, 8, 2, 3), options);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(few.neighbors[i].size(), 6u);
  // Identical vectors: still never itself.
  const FisherVectors same = FisherVectors::Ones(5, 8) / std::sqrt(8.f);
  const KnnSearchResult ties = FindNearestNeighbors(same, options);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(ties.neighbors[i].size(), 4u);
    for (const Neighbor& nb : ties.neighbors[i]) EXPECT_NE(nb.index, i);
  }
}

TEST(KnnIndex, HnswAgreesWithExactSearchAndIsDeterministic) {
  const FisherVectors x = ClusteredVectors(600, 64, 30, 4);
  KnnSearchOptions exact;
  exact.num_neighbors = 10;
  KnnSearchOptions approx = exact;
  approx.exact_search_max_images = 100;
  const KnnSearchResult a = FindNearestNeighbors(x, exact);
  const KnnSearchResult b = FindNearestNeighbors(x, approx);
  EXPECT_TRUE(a.exact);
  EXPECT_FALSE(b.exact);
  EXPECT_EQ(KnnIndexName(600, approx), "IndexHNSWFlat");
  int found = 0, total = 0;
  for (int i = 0; i < 600; ++i) {
    std::set<int> truth;
    for (const auto& nb : a.neighbors[i]) truth.insert(nb.index);
    for (const auto& nb : b.neighbors[i]) found += truth.count(nb.index);
    total += static_cast<int>(truth.size());
  }
  EXPECT_GT(double(found) / total, 0.95);
  const KnnSearchResult c = FindNearestNeighbors(x, approx);
  for (int i = 0; i < 600; ++i) {
    ASSERT_EQ(b.neighbors[i].size(), c.neighbors[i].size());
    for (size_t j = 0; j < b.neighbors[i].size(); ++j) EXPECT_EQ(b.neighbors[i][j].index, c.neighbors[i][j].index);
  }
}

}  // namespace
}  // namespace salientgs
