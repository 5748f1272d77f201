#include "colmap_ext/retrieval/pca.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

TEST(Pca, FindsTheDominantDirections) {
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.f, 1.f);
  // Variance 100 along (1,1,0,0)/sqrt2, 9 along e3, 0.01 elsewhere.
  DescriptorMatrix x(2000, 6);
  for (int r = 0; r < x.rows(); ++r) {
    const float a = 10.f * g(rng), b = 3.f * g(rng);
    for (int c = 0; c < 6; ++c) x(r, c) = 0.1f * g(rng) + 5.f;
    x(r, 0) += a / std::sqrt(2.f);
    x(r, 1) += a / std::sqrt(2.f);
    x(r, 2) += b;
  }
  PcaProjection pca;
  pca.Fit(x, 2);
  EXPECT_EQ(pca.InputDims(), 6);
  EXPECT_EQ(pca.OutputDims(), 2);
  EXPECT_GT(pca.ExplainedVariance(), 0.99);
  const DescriptorMatrix y = pca.Project(x);
  ASSERT_EQ(y.cols(), 2);
  EXPECT_NEAR(y.col(0).mean(), 0.f, 0.05);
  const float var0 = y.col(0).squaredNorm() / y.rows();
  const float var1 = y.col(1).squaredNorm() / y.rows();
  EXPECT_NEAR(var0, 100.f, 8.f);
  EXPECT_NEAR(var1, 9.f, 1.f);
  // Deterministic signs: refitting gives the same projection.
  PcaProjection again;
  again.Fit(x, 2);
  EXPECT_TRUE(again.Project(x).isApprox(y));
}

TEST(Pca, IdentityKeepsData) {
  PcaProjection pca;
  pca.SetIdentity(3);
  DescriptorMatrix x = DescriptorMatrix::Random(4, 3);
  EXPECT_EQ(pca.Project(x), x);
  EXPECT_THROW(pca.Project(DescriptorMatrix::Random(4, 5)), Error);
}

}  // namespace
}  // namespace salientgs
