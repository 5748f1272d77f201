// The CPU path of the per-pair reductions on exact two-view geometry: the true
// essential matrix and translation are null vectors of their forms, the sign
// vote and the masks keep the true inliers and drop a corrupted match.
#include "colmap_ext/global_sfm/pair_reductions.h"

#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cuda/include/gs_cuda/sfm_math.h"

namespace salientgs {
namespace {

struct TwoViewScene {
  ViewGraph graph;
  std::vector<std::vector<Eigen::Vector3d>> bearings;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

// Image 0 at the origin, image 1 with x2 ~ R x1 + t; match k = keypoint k in both.
TwoViewScene MakeScene(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  TwoViewScene s;
  s.R = Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
  s.t = Eigen::Vector3d(-1, 0.1, 0.05).normalized();
  s.graph.images.resize(2);
  s.bearings.resize(2);
  ImagePair pair;
  pair.image_idx1 = 0;
  pair.image_idx2 = 1;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d X(u(rng), u(rng), 4 + u(rng));
    s.bearings[0].push_back(X.normalized());
    s.bearings[1].push_back((s.R * X + s.t).normalized());
    pair.matches.emplace_back(k, k);
  }
  s.graph.pairs.push_back(pair);
  return s;
}

TEST(PairReductions, GatherKeepsPairsAndGlobalIndices) {
  TwoViewScene s = MakeScene(10, 1);
  s.graph.pairs.push_back(s.graph.pairs[0]);
  s.graph.pairs[1].matches.resize(3);
  const PairMatchSet set = GatherPairMatches(s.bearings, s.graph, {1, 0});
  ASSERT_EQ(set.NumPairs(), 2);
  EXPECT_EQ(set.offsets, (std::vector<int64_t>{0, 3, 13}));
  EXPECT_EQ(set.bearings.size(), 3u * 20);
  // Image 1's keypoints follow image 0's in the flat bearings.
  EXPECT_EQ(set.matches[0], 0);
  EXPECT_EQ(set.matches[1], 10);
  EXPECT_EQ(set.matches[2 * 12 + 1], 19);
}

TEST(PairReductions, ExactEssentialMatrixIsANullVectorOfTheForm) {
  const TwoViewScene s = MakeScene(300, 2);
  const PairMatchSet set = GatherPairMatches(s.bearings, s.graph, {0});
  const PairReducer reducer(set, /*use_cuda=*/false);
  Eigen::Matrix3d tx;
  tx << 0, -s.t(2), s.t(1), s.t(2), 0, -s.t(0), -s.t(1), s.t(0), 0;
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> E = (tx * s.R).normalized();
  const std::vector<double> f(E.data(), E.data() + 9);
  std::vector<uint8_t> active(300, 1);
  active[5] = 0;
  std::vector<double> forms;
  std::vector<int64_t> counts;
  for (const bool least_squares : {true, false}) {
    reducer.EpipolarForms(f, active, least_squares, 1e-4, &forms, &counts);
    EXPECT_EQ(counts[0], 299);
    const Eigen::Matrix<double, 9, 9> W = FormToMatrix<9>(forms.data());
    const Eigen::Map<const Eigen::Matrix<double, 9, 1>> fv(f.data());
    EXPECT_LT(fv.dot(W * fv), 1e-12 * W.trace());
    EXPECT_GT(W.trace(), 1.0);
  }
  // Pruning: exact matches stay, a corrupted one and an inactive one go.
  TwoViewScene bad = MakeScene(300, 2);
  bad.bearings[1][7] = (bad.bearings[1][7] + Eigen::Vector3d(0.05, -0.03, 0)).normalized();
  const PairMatchSet bad_set = GatherPairMatches(bad.bearings, bad.graph, {0});
  std::vector<uint8_t> pruned;
  PairReducer(bad_set, false).EpipolarPrune(f, active, 1e-3, &pruned);
  for (int k = 0; k < 300; ++k) EXPECT_EQ(pruned[k], k == 5 || k == 7 ? 0 : 1) << k;
}

TEST(PairReductions, TrueTranslationWinsTheFormTheVoteAndTheSupport) {
  TwoViewScene s = MakeScene(400, 3);
  s.bearings[1][11] = (s.bearings[1][11] + Eigen::Vector3d(0.0, 0.08, 0)).normalized();  // an outlier
  const PairMatchSet set = GatherPairMatches(s.bearings, s.graph, {0});
  const PairReducer reducer(set, false);
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = s.R;
  const std::vector<double> R(Rr.data(), Rr.data() + 9);
  std::vector<uint8_t> all(400, 1);
  std::vector<double> forms;
  const double min_sin = std::sin(0.5 * M_PI / 180);
  reducer.TranslationForms(R, {0, 0, 0}, all, min_sin, /*unweighted=*/true, 1e-4, &forms);
  Eigen::Vector3d t = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(FormToMatrix<3>(forms.data())).eigenvectors().col(0);
  EXPECT_GT(std::abs(t.dot(s.t)), 1 - 1e-4);  // one outlier moves the least-squares fit a little
  // IRLS from there: the outlier is down-weighted.
  reducer.TranslationForms(R, {t(0), t(1), t(2)}, all, min_sin, false, 1e-4, &forms);
  t = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(FormToMatrix<3>(forms.data())).eigenvectors().col(0);
  EXPECT_GT(std::abs(t.dot(s.t)), 1 - 1e-7);
  // The vote picks the sign of the true translation, for either sign of the start.
  for (const double sign : {1.0, -1.0}) {
    const std::vector<double> ts = {sign * s.t(0), sign * s.t(1), sign * s.t(2)};
    std::vector<int> positive, negative;
    reducer.TranslationSigns(R, ts, all, min_sin, 0.01, &positive, &negative);
    EXPECT_EQ(sign > 0 ? positive[0] : negative[0], 399);
    EXPECT_EQ(sign > 0 ? negative[0] : positive[0], 0);
  }
  std::vector<uint8_t> mask = all;
  mask[3] = 0;
  std::vector<int> support;
  reducer.TranslationSupport(R, {s.t(0), s.t(1), s.t(2)}, min_sin, 0.01, &mask, &support);
  EXPECT_EQ(support[0], 398);
  for (int k = 0; k < 400; ++k) EXPECT_EQ(mask[k], k == 3 || k == 11 ? 0 : 1) << k;
}

// The fused CPU pass equals the chained reductions it replaces (IRLS forms and
// eigenvectors, sign vote, support), on two pairs with an outlier, a fit subset
// and a sign flip to make.
TEST(PairReductions, EstimateTranslationsEqualsTheChainedReductions) {
  TwoViewScene s = MakeScene(400, 4);
  s.bearings[1][11] = (s.bearings[1][11] + Eigen::Vector3d(0.0, 0.08, 0)).normalized();
  s.graph.pairs.push_back(s.graph.pairs[0]);
  s.graph.pairs[1].matches.resize(150);
  const PairMatchSet set = GatherPairMatches(s.bearings, s.graph, {0, 1});
  const PairReducer reducer(set, false);
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = s.R;
  std::vector<double> R(Rr.data(), Rr.data() + 9);
  R.insert(R.end(), Rr.data(), Rr.data() + 9);
  std::vector<uint8_t> active(set.NumMatches(), 1), fit(set.NumMatches(), 0);
  active[3] = 0;
  for (size_t k = 0; k < fit.size(); ++k) fit[k] = active[k] && k % 3 != 1;
  const double min_sin = std::sin(0.5 * M_PI / 180);
  const int num_irls = 4;

  std::vector<double> t(6, 0.0), forms;
  for (int it = 0; it <= num_irls; ++it) {
    reducer.TranslationForms(R, t, fit, min_sin, it == 0, 1e-4, &forms);
    for (int p = 0; p < 2; ++p) {
      const Eigen::Vector3d v = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(FormToMatrix<3>(&forms[6 * p]))
                                    .eigenvectors().col(0).normalized();
      for (int c = 0; c < 3; ++c) t[3 * p + c] = v(c);
    }
  }
  std::vector<int> positive, negative, support;
  reducer.TranslationSigns(R, t, active, min_sin, 0.01, &positive, &negative);
  for (int p = 0; p < 2; ++p) {
    if (negative[p] > positive[p]) {
      for (int c = 0; c < 3; ++c) t[3 * p + c] = -t[3 * p + c];
    }
  }
  std::vector<uint8_t> mask = active;
  reducer.TranslationSupport(R, t, min_sin, 0.01, &mask, &support);

  std::vector<double> fused_t;
  std::vector<int> fused_support;
  std::vector<uint8_t> fused_mask = active;
  reducer.EstimateTranslations(R, fit, num_irls, min_sin, 1e-4, 0.01, &fused_mask, &fused_t, &fused_support);
  EXPECT_EQ(fused_t, t);
  EXPECT_EQ(fused_support, support);
  EXPECT_EQ(fused_mask, mask);
  EXPECT_GT(Eigen::Map<const Eigen::Vector3d>(&fused_t[0]).dot(s.t), 1 - 1e-7);
  EXPECT_EQ(fused_mask[11], 0);
}

TEST(PairReductions, DeviceOption) {
  SfmDevice device = SfmDevice::kCpu;
  for (const char* name : {"auto", "cpu", "cuda"}) {
    EXPECT_TRUE(EnumFromName(name, &device)) << name;
    EXPECT_STREQ(EnumToName(device), name);
  }
  EXPECT_FALSE(EnumFromName("gpu", &device));
  EXPECT_EQ(EnumNameList<SfmDevice>(), "auto | cpu | cuda");
  EXPECT_FALSE(UseCudaForSfm(SfmDevice::kCpu));
}

}  // namespace
}  // namespace salientgs
