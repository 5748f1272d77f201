#include "colmap_ext/matching/sift_matcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "colmap_ext/util/logging.h"
#include "tests/colmap_ext/matching/random_descriptors.h"

namespace salientgs {
namespace {

// COLMAP 3.8's brute-force CPU matcher written out plainly: the full integer dot-product
// matrix, one scan per row (and per column for the cross check).
FeatureMatches ReferenceMatches(const FeatureDescriptors& d1, const FeatureDescriptors& d2,
                                const SiftMatchingOptions& o) {
  const int n1 = static_cast<int>(d1.rows()), n2 = static_cast<int>(d2.rows());
  std::vector<int> dots(static_cast<size_t>(n1) * n2);
  for (int i = 0; i < n1; ++i)
    for (int j = 0; j < n2; ++j) {
      int s = 0;
      for (int k = 0; k < 128; ++k) s += int(d1(i, k)) * int(d2(j, k));
      dots[static_cast<size_t>(i) * n2 + j] = s;
    }
  auto one_way = [&](int rows, int cols, auto at) {
    std::vector<int> best_of(rows, -1);
    for (int r = 0; r < rows; ++r) {
      int best_c = -1, best = 0, second = 0;
      for (int c = 0; c < cols; ++c) {
        const int d = at(r, c);
        if (d > best) {
          best_c = c;
          second = best;
          best = d;
        } else if (d > second) {
          second = d;
        }
      }
      if (best_c == -1) continue;
      const float norm = 1.0f / (512.0f * 512.0f);
      const float b = std::acos(std::min(norm * best, 1.0f));
      if (b > static_cast<float>(o.max_distance)) continue;
      const float s = std::acos(std::min(norm * second, 1.0f));
      if (b >= static_cast<float>(o.max_ratio) * s) continue;
      best_of[r] = best_c;
    }
    return best_of;
  };
  const auto m12 = one_way(n1, n2, [&](int r, int c) { return dots[static_cast<size_t>(r) * n2 + c]; });
  const auto m21 = one_way(n2, n1, [&](int r, int c) { return dots[static_cast<size_t>(c) * n2 + r]; });
  FeatureMatches out;
  for (int i = 0; i < n1; ++i) {
    if (m12[i] == -1 || (o.cross_check && m21[m12[i]] != i)) continue;
    FeatureMatch m;
    m.point2D_idx1 = i;
    m.point2D_idx2 = m12[i];
    out.push_back(m);
  }
  return out;
}

// descriptors2 holds noisy copies of a share of descriptors1's rows (shuffled),
// exact duplicates (ties) and unrelated rows.
std::pair<FeatureDescriptors, FeatureDescriptors> PlantedPair(int n1, int n2, std::mt19937* rng) {
  FeatureDescriptors d1 = testing::RandomSiftDescriptors(n1, rng);
  FeatureDescriptors d2 = testing::RandomSiftDescriptors(n2, rng);
  std::vector<int> order(n2);
  for (int j = 0; j < n2; ++j) order[j] = j;
  std::shuffle(order.begin(), order.end(), *rng);
  const int planted = std::min(n1, n2) / 2;
  for (int p = 0; p < planted; ++p) {
    const int i = p % n1, j = order[p];
    testing::PerturbRow(&d1(i, 0), 6, rng, &d2(j, 0));
  }
  // Ties: a row of d1 twice in d2 (the ratio test must reject it), a row of d2 twice in d1.
  if (n2 > planted + 1) {
    d2.row(order[planted]) = d1.row(0);
    d2.row(order[planted + 1]) = d1.row(0);
  }
  if (n1 > 3) d1.row(n1 - 1) = d1.row(n1 - 2);
  return {d1, d2};
}

void ExpectSameMatches(const FeatureMatches& expected, const FeatureMatches& actual) {
  ASSERT_EQ(expected.size(), actual.size());
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(expected[k].point2D_idx1, actual[k].point2D_idx1) << k;
    EXPECT_EQ(expected[k].point2D_idx2, actual[k].point2D_idx2) << k;
  }
}

TEST(SiftMatcher, ReproducesColmapsBruteForceMatcherOnBothKernels) {
  std::mt19937 rng(3);
  // Sizes off the 4-row blocks and across the 256-column sweeps.
  for (const auto& [n1, n2] : std::vector<std::pair<int, int>>{{37, 53}, {1, 9}, {300, 601}, {517, 260}}) {
    const auto [d1, d2] = PlantedPair(n1, n2, &rng);
    const MatchingDescriptors m1(d1), m2(d2);
    for (const bool cross_check : {true, false}) {
      for (const double max_ratio : {0.8, 0.95}) {
        SiftMatchingOptions o;
        o.cross_check = cross_check;
        o.max_ratio = max_ratio;
        const FeatureMatches expected = ReferenceMatches(d1, d2, o);
        SCOPED_TRACE(::testing::Message() << n1 << "x" << n2 << " cross_check " << cross_check << " ratio "
                                          << max_ratio);
        if (n1 >= 37) EXPECT_GT(expected.size(), static_cast<size_t>(std::min(n1, n2) / 4));  // planted ones found
        ExpectSameMatches(expected, MatchSiftDescriptors(m1, m2, o, MatchingKernel::kPortable));
        ExpectSameMatches(expected, MatchSiftDescriptors(m1, m2, o, MatchingKernel::kAuto));
      }
    }
  }
}

TEST(SiftMatcher, DistanceThresholdAndTiesFollowColmap) {
  std::mt19937 rng(5);
  const auto [d1, d2] = PlantedPair(64, 64, &rng);
  const MatchingDescriptors m1(d1), m2(d2);
  SiftMatchingOptions o;
  o.max_distance = 0.05;  // only the closest planted copies survive
  const FeatureMatches tight = MatchSiftDescriptors(m1, m2, o);
  ExpectSameMatches(ReferenceMatches(d1, d2, o), tight);
  EXPECT_LT(tight.size(), MatchSiftDescriptors(m1, m2, SiftMatchingOptions()).size());
  // Row 0 of d1 has two identical best rows in d2: never matched.
  for (const FeatureMatch& m : MatchSiftDescriptors(m1, m2, SiftMatchingOptions())) EXPECT_NE(m.point2D_idx1, 0u);
}

TEST(SiftMatcher, EmptyAndMalformedDescriptors) {
  std::mt19937 rng(1);
  const MatchingDescriptors some(testing::RandomSiftDescriptors(10, &rng)), none{FeatureDescriptors(0, 128)};
  EXPECT_TRUE(MatchSiftDescriptors(some, none, SiftMatchingOptions()).empty());
  EXPECT_TRUE(MatchSiftDescriptors(none, some, SiftMatchingOptions()).empty());
  EXPECT_THROW(MatchingDescriptors(FeatureDescriptors(4, 64)), Error);
}

TEST(SiftMatchingOptions, ReadFromTheForwardedColmapArguments) {
  const SiftMatchingOptions d = ReadSiftMatchingOptions({});
  EXPECT_EQ(d.max_ratio, 0.8);
  EXPECT_EQ(d.max_distance, 0.7);
  EXPECT_TRUE(d.cross_check);
  EXPECT_EQ(d.min_num_inliers, 15);
  const SiftMatchingOptions o = ReadSiftMatchingOptions(
      {"--SiftMatching.max_ratio", "0.7", "--SiftMatching.max_num_trials", "500", "--SiftMatching.cross_check", "0",
       "--SiftMatching.min_num_inliers", "30"});
  EXPECT_EQ(o.max_ratio, 0.7);
  EXPECT_FALSE(o.cross_check);
  EXPECT_EQ(o.min_num_inliers, 30);
  try {
    ReadSiftMatchingOptions({"--SiftMatching.max_ratio", "abc"});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("SiftMatching"), std::string::npos);
  }
  EXPECT_THROW(ReadSiftMatchingOptions({"--SiftMatching.max_ratio", "-1"}), Error);
}

}  // namespace
}  // namespace salientgs
