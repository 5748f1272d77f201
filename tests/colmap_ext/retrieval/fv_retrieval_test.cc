#include "colmap_ext/retrieval/fv_retrieval.h"

#include <gtest/gtest.h>

#include <set>

#include "colmap_ext/retrieval/view_graph.h"
#include "colmap_ext/util/logging.h"
#include "tests/colmap_ext/retrieval/synthetic_places.h"

namespace salientgs {
namespace {

FvMstMatchingOptions SmallOptions(int k) {
  FvMstMatchingOptions o;
  o.num_neighbors = k;
  o.num_components = 16;
  o.descriptors_per_image = 200;
  o.max_training_descriptors = 8000;
  return o;
}

int NumComponents(const RetrievalResult& r, int n) {
  std::vector<SimilarityEdge> edges;
  for (const auto& p : r.pairs) edges.push_back({p.image1, p.image2, p.similarity});
  std::vector<int> labels;
  return ConnectedComponents(n, edges, &labels);
}

TEST(FvRetrieval, ImagesOfTheSamePlaceRetrieveEachOther) {
  const auto places = testing::MakeSyntheticPlaces(5, 8, 300);
  const RetrievalResult r = RetrieveImagePairs(places.descriptors, places.names, SmallOptions(5));
  ASSERT_FALSE(r.pairs.empty());
  int same = 0, knn = 0;
  for (const auto& p : r.pairs) {
    EXPECT_LT(p.image1, p.image2);
    if (!(p.sources & kPairFromKnn)) continue;
    ++knn;
    same += places.place[p.image1] == places.place[p.image2];
  }
  // k = 5 < 7 other images of the same place: every k-NN pair should be same-place.
  EXPECT_GE(same, knn * 0.98) << same << " of " << knn;
  // Unrelated places: the k-NN graph falls apart (at most one piece per place,
  // a stray cross-place neighbour may join two), and bridges rejoin it.
  EXPECT_GE(r.stats.components_before, 2);
  EXPECT_LE(r.stats.components_before, 5);
  EXPECT_EQ(r.stats.components_after, 1);
  EXPECT_EQ(r.stats.num_tree_only_pairs, r.stats.components_before - 1);
  EXPECT_EQ(NumComponents(r, 40), 1);
  EXPECT_EQ(r.descriptor_dims, 64);
  EXPECT_EQ(r.fisher_vector_dims, 2 * 16 * 64);
  EXPECT_LE(r.stats.num_pairs, 40 * 39 / 2);
}

TEST(FvRetrieval, DeterministicForAFixedSeed) {
  const auto places = testing::MakeSyntheticPlaces(3, 6, 250, 9);
  FvMstMatchingOptions o = SmallOptions(4);
  const RetrievalResult a = RetrieveImagePairs(places.descriptors, places.names, o);
  const RetrievalResult b = RetrieveImagePairs(places.descriptors, places.names, o);
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  for (size_t i = 0; i < a.pairs.size(); ++i) {
    EXPECT_EQ(a.pairs[i].image1, b.pairs[i].image1);
    EXPECT_EQ(a.pairs[i].image2, b.pairs[i].image2);
    EXPECT_EQ(a.pairs[i].similarity, b.pairs[i].similarity);
  }
}

TEST(FvRetrieval, KAtLeastNGivesAllPairs) {
  const auto places = testing::MakeSyntheticPlaces(2, 3, 200);
  const RetrievalResult r = RetrieveImagePairs(places.descriptors, places.names, SmallOptions(20));
  EXPECT_EQ(r.pairs.size(), 15u);
  EXPECT_EQ(r.stats.components_before, 1);
}

TEST(FvRetrieval, OneOrTwoImages) {
  const auto places = testing::MakeSyntheticPlaces(1, 2, 200);
  const RetrievalResult r = RetrieveImagePairs(places.descriptors, places.names, SmallOptions(20));
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_EQ(r.pairs[0].image1, 0);
  EXPECT_EQ(r.pairs[0].image2, 1);
  EXPECT_THROW(RetrieveImagePairs({places.descriptors[0]}, {places.names[0]}, SmallOptions(20)), Error);
  EXPECT_THROW(RetrieveImagePairs({}, {}, SmallOptions(20)), Error);
}

TEST(FvRetrieval, ImagesWithoutFeaturesAreSkippedAndTheRestStaysConnected) {
  auto places = testing::MakeSyntheticPlaces(3, 4, 200);
  places.descriptors[1] = FeatureDescriptors(0, 128);
  places.descriptors[6] = FeatureDescriptors(0, 128);
  const RetrievalResult r = RetrieveImagePairs(places.descriptors, places.names, SmallOptions(3));
  EXPECT_EQ(r.skipped_images, (std::vector<int>{1, 6}));
  EXPECT_EQ(r.stats.num_images, 10);
  EXPECT_EQ(r.stats.components_after, 1);
  std::set<int> seen;
  for (const auto& p : r.pairs) {
    seen.insert(p.image1);
    seen.insert(p.image2);
  }
  EXPECT_EQ(seen.count(1), 0u);
  EXPECT_EQ(seen.count(6), 0u);
  EXPECT_EQ(seen.size(), 10u);
  // 12 nodes with two isolated: exactly those two components besides the rest.
  EXPECT_EQ(NumComponents(r, 12), 3);
}

TEST(FvRetrieval, SequentialOverlapAddsNameOrderPairs) {
  const auto places = testing::MakeSyntheticPlaces(2, 5, 200);
  FvMstMatchingOptions o = SmallOptions(1);
  o.sequential_overlap = 2;
  const RetrievalResult r = RetrieveImagePairs(places.descriptors, places.names, o);
  // Names sort as p0_0..p0_4, p1_0..p1_4 = input order here.
  std::set<std::pair<int, int>> pairs;
  for (const auto& p : r.pairs) pairs.insert({p.image1, p.image2});
  for (int i = 0; i + 1 < 10; ++i) EXPECT_TRUE(pairs.count({i, i + 1})) << i;
  for (int i = 0; i + 2 < 10; ++i) EXPECT_TRUE(pairs.count({i, i + 2})) << i;
}

TEST(FvRetrieval, NoPcaAndHnswPathsWork) {
  const auto places = testing::MakeSyntheticPlaces(4, 6, 200, 5);
  FvMstMatchingOptions o = SmallOptions(4);
  o.pca_dims = 0;
  o.exact_search_max_images = 10;  // approximate index for 24 images
  const RetrievalResult r = RetrieveImagePairs(places.descriptors, places.names, o);
  EXPECT_EQ(r.descriptor_dims, 128);
  EXPECT_FALSE(r.stats.exact_search);
  EXPECT_EQ(r.stats.components_after, 1);
  int same = 0, knn = 0;
  for (const auto& p : r.pairs) {
    if (!(p.sources & kPairFromKnn)) continue;
    ++knn;
    same += places.place[p.image1] == places.place[p.image2];
  }
  EXPECT_GE(same, knn * 0.95);
}

TEST(FvMstMatchingOptions, CheckRejectsBadValues) {
  FvMstMatchingOptions o;
  EXPECT_TRUE(o.Check());
  o.num_neighbors = 0;
  EXPECT_FALSE(o.Check());
  o = FvMstMatchingOptions();
  o.num_components = 0;
  EXPECT_FALSE(o.Check());
  o = FvMstMatchingOptions();
  o.pca_dims = 129;
  EXPECT_FALSE(o.Check());
  o = FvMstMatchingOptions();
  o.sequential_overlap = -1;
  EXPECT_FALSE(o.Check());
  o = FvMstMatchingOptions();
  o.num_threads = 0;
  EXPECT_FALSE(o.Check());
  EXPECT_THROW(RetrieveImagePairs({}, {}, o), Error);
}

}  // namespace
}  // namespace salientgs
