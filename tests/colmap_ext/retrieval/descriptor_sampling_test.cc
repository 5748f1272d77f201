#include "colmap_ext/retrieval/descriptor_sampling.h"

#include <gtest/gtest.h>

#include <set>

#include "tests/colmap_ext/retrieval/synthetic_places.h"

namespace salientgs {
namespace {

TEST(DescriptorSampling, RowIndicesAreDistinctSortedAndSeeded) {
  const std::vector<int> a = SampleRowIndices(1000, 100, 42);
  ASSERT_EQ(a.size(), 100u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::set<int>(a.begin(), a.end()).size(), 100u);
  EXPECT_GE(a.front(), 0);
  EXPECT_LT(a.back(), 1000);
  EXPECT_EQ(a, SampleRowIndices(1000, 100, 42));
  EXPECT_NE(a, SampleRowIndices(1000, 100, 43));
  EXPECT_EQ(SampleRowIndices(5, 10, 1), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(SampleRowIndices(0, 10, 1).empty());
}

TEST(DescriptorSampling, ImageSampleIsIdempotentAndPerImage) {
  const auto places = testing::MakeSyntheticPlaces(1, 1, 500);
  const FeatureDescriptors& d = places.descriptors[0];
  const FeatureDescriptors s = SampleImageDescriptors(d, 100, 42, 3);
  ASSERT_EQ(s.rows(), 100);
  EXPECT_EQ(SampleImageDescriptors(s, 100, 42, 3), s);
  EXPECT_NE(SampleImageDescriptors(d, 100, 42, 4), s);
  EXPECT_EQ(SampleImageDescriptors(d, 1000, 42, 3), d);
}

TEST(DescriptorSampling, RootSiftRowsHaveUnitNorm) {
  FeatureDescriptors d(3, 128);
  d.setZero();
  d.row(0).setConstant(45);  // norm ~509
  d(1, 5) = 200;
  const DescriptorMatrix f = ToUnitRootSift(d, {0, 1, 2});
  EXPECT_NEAR(f.row(0).norm(), 1.f, 1e-6);
  EXPECT_NEAR(f(1, 5), 1.f, 1e-6);
  EXPECT_EQ(f.row(2).norm(), 0.f);  // a zero row stays zero
}

TEST(DescriptorSampling, TrainingSampleIsSpreadOverImages) {
  std::vector<FeatureDescriptors> images;
  for (int rows : {10, 1000, 1000, 0}) {
    // Image i's rows are non-zero only in column i, so a sampled row names its image.
    FeatureDescriptors d = FeatureDescriptors::Zero(rows, 128);
    d.col(images.size()).setConstant(100);
    images.push_back(d);
  }
  const DescriptorMatrix t = SampleTrainingDescriptors(images, 300, 42);
  ASSERT_EQ(t.rows(), 300);
  std::vector<int> count(4, 0);
  for (int r = 0; r < t.rows(); ++r) {
    EXPECT_NEAR(t.row(r).norm(), 1.f, 1e-5);
    Eigen::Index col;
    t.row(r).maxCoeff(&col);
    ASSERT_LT(col, 4);
    ++count[col];
  }
  EXPECT_EQ(count[0], 10);  // the short image gives all it has
  EXPECT_EQ(count[1], 145);
  EXPECT_EQ(count[2], 145);
  EXPECT_EQ(count[3], 0);
  EXPECT_EQ(SampleTrainingDescriptors(images, 300, 42), t);
  EXPECT_EQ(SampleTrainingDescriptors(images, 5000, 42).rows(), 2010);
}

}  // namespace
}  // namespace salientgs
