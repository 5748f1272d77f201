#include "colmap_ext/retrieval/fisher_vector.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/retrieval/gmm.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

// M well-separated unit-variance blobs in D dims.
struct Blobs {
  int m = 4, d = 8;
  std::vector<float> centres;  // m x d
  DescriptorMatrix Sample(int component, int rows, std::mt19937* rng) const {
    std::normal_distribution<float> g(0.f, 0.1f);
    DescriptorMatrix x(rows, d);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < d; ++c) x(r, c) = centres[component * d + c] + g(*rng);
    return x;
  }
};

Blobs MakeBlobs() {
  Blobs b;
  b.centres.assign(b.m * b.d, 0.f);
  for (int k = 0; k < b.m; ++k) b.centres[k * b.d + k] = 3.f;  // centre k on axis k
  return b;
}

GaussianMixture TrueMixture(const Blobs& b) {
  GaussianMixture gmm;
  gmm.SetParameters(b.m, b.d, b.centres, std::vector<float>(b.m * b.d, 0.01f),
                    std::vector<float>(b.m, 1.f / b.m));
  return gmm;
}

// Energy of component k's mean and variance blocks.
double BlockEnergy(const Eigen::VectorXf& fv, int m, int d, int k) {
  return fv.segment(k * d, d).squaredNorm() + fv.segment(m * d + k * d, d).squaredNorm();
}

TEST(FisherVector, SetFromOneComponentIsDominatedByItsBlock) {
  const Blobs b = MakeBlobs();
  const GaussianMixture gmm = TrueMixture(b);
  std::mt19937 rng(1);
  for (int k = 0; k < b.m; ++k) {
    // Shifted off the centre so the gradient is non-zero.
    DescriptorMatrix x = b.Sample(k, 200, &rng);
    x.col((k + 1) % b.d).array() += 0.2f;
    const Eigen::VectorXf fv = EncodeFisherVector(gmm, x);
    ASSERT_EQ(fv.size(), FisherVectorDims(gmm));
    EXPECT_NEAR(fv.norm(), 1.f, 1e-4);
    const double own = BlockEnergy(fv, b.m, b.d, k);
    EXPECT_GT(own, 0.99) << "component " << k;
  }
}

TEST(FisherVector, EmptySetGivesZeroVector) {
  const GaussianMixture gmm = TrueMixture(MakeBlobs());
  EXPECT_EQ(EncodeFisherVector(gmm, DescriptorMatrix(0, 8)).norm(), 0.f);
}

TEST(FisherVector, ParallelEncodingEqualsSerial) {
  const Blobs b = MakeBlobs();
  const GaussianMixture gmm = TrueMixture(b);
  std::mt19937 rng(2);
  std::vector<DescriptorMatrix> sets;
  for (int i = 0; i < 9; ++i) sets.push_back(b.Sample(i % b.m, 50 + i, &rng));
  const FisherVectors all = EncodeFisherVectors(gmm, 9, [&](int i) { return sets[i]; }, 2);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(all.row(i).transpose(), EncodeFisherVector(gmm, sets[i])) << i;
  }
}

TEST(Gmm, RecoversSeparatedComponentsDeterministically) {
  const Blobs b = MakeBlobs();
  std::mt19937 rng(3);
  DescriptorMatrix x(4 * 500, b.d);
  for (int k = 0; k < b.m; ++k) x.middleRows(k * 500, 500) = b.Sample(k, 500, &rng);
  GmmTrainingOptions options;
  options.num_components = b.m;
  GaussianMixture gmm;
  gmm.Train(x, options);
  ASSERT_EQ(gmm.NumComponents(), b.m);
  ASSERT_EQ(gmm.Dims(), b.d);
  // Every true centre has a learned mean within 0.1 and a prior near 1/4.
  for (int k = 0; k < b.m; ++k) {
    double best = 1e9;
    int arg = -1;
    for (int j = 0; j < b.m; ++j) {
      double dist = 0;
      for (int c = 0; c < b.d; ++c) dist += std::pow(gmm.Means()[j * b.d + c] - b.centres[k * b.d + c], 2);
      if (dist < best) best = dist, arg = j;
    }
    EXPECT_LT(std::sqrt(best), 0.1) << k;
    EXPECT_NEAR(gmm.Priors()[arg], 0.25, 0.02);
    EXPECT_NEAR(gmm.Variances()[arg * b.d], 0.01, 0.004);
  }
  GaussianMixture again;
  again.Train(x, options);
  EXPECT_EQ(again.Means(), gmm.Means());
  EXPECT_EQ(again.Variances(), gmm.Variances());
  EXPECT_EQ(again.Priors(), gmm.Priors());
}

TEST(Gmm, RejectsTooFewSamples) {
  GmmTrainingOptions options;
  options.num_components = 10;
  GaussianMixture gmm;
  EXPECT_THROW(gmm.Train(DescriptorMatrix::Zero(5, 8), options), Error);
}

}  // namespace
}  // namespace salientgs
