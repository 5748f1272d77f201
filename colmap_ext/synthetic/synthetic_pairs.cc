// Pair-level parts of the database generator: outlier injection and the
// k-nearest-camera pair selection.
#include "colmap_ext/synthetic/synthetic_pairs.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace salientgs {

// Re-points a random subset of the matches' second keypoints (see the options).
void InjectOutliers(const SyntheticDatabaseOptions& options, const Eigen::Matrix3d& F_true,
                    const std::vector<SyntheticObservation>& obs1, const std::vector<SyntheticObservation>& obs2,
                    std::mt19937_64* rng, SyntheticVerifiedPair* pair) {
  FeatureMatches& matches = pair->geometry.inlier_matches;
  const int num = static_cast<int>(matches.size());
  pair->is_outlier.assign(num, 0);
  if (options.epipolar_outlier_fraction <= 0 && options.random_outlier_fraction <= 0) return;
  std::binomial_distribution<int> num_epipolar(num, options.epipolar_outlier_fraction);
  std::binomial_distribution<int> num_random(num, options.random_outlier_fraction);
  const int n_epipolar = options.epipolar_outlier_fraction > 0 ? num_epipolar(*rng) : 0;
  const int n_random = std::min(num - n_epipolar, options.random_outlier_fraction > 0 ? num_random(*rng) : 0);
  std::vector<int> order(num);
  std::iota(order.begin(), order.end(), 0);
  for (int k = 0; k < n_epipolar + n_random; ++k) {  // partial Fisher-Yates
    std::uniform_int_distribution<int> pick(k, num - 1);
    std::swap(order[k], order[pick(*rng)]);
  }
  std::vector<uint32_t> candidates;
  for (int k = 0; k < n_epipolar + n_random; ++k) {
    FeatureMatch& m = matches[order[k]];
    candidates.clear();
    if (k < n_epipolar) {
      const Eigen::Vector3d line = F_true * obs1[m.point2D_idx1].undistorted;
      const double scale = std::hypot(line(0), line(1));
      for (size_t c = 0; c < obs2.size(); ++c) {
        if (c == m.point2D_idx2) continue;
        if (std::abs(line.dot(obs2[c].undistorted)) < options.epipolar_outlier_max_distance * scale) {
          candidates.push_back(static_cast<uint32_t>(c));
        }
      }
    } else if (obs2.size() > 1) {
      std::uniform_int_distribution<uint32_t> pick(0, static_cast<uint32_t>(obs2.size()) - 2);
      uint32_t c = pick(*rng);
      candidates.push_back(c >= m.point2D_idx2 ? c + 1 : c);
    }
    if (candidates.empty()) continue;  // as the python: no candidate, no outlier
    std::uniform_int_distribution<size_t> pick(0, candidates.size() - 1);
    m.point2D_idx2 = candidates[pick(*rng)];
    pair->is_outlier[order[k]] = 1;
  }
}

// allowed[i] = sorted j > i that may pair with i (k-nearest centres, symmetrised).
std::vector<std::vector<uint32_t>> NearestCameraPairs(const std::vector<Rigid3d>& poses, int k) {
  const int n = static_cast<int>(poses.size());
  std::vector<std::vector<uint32_t>> allowed(n);
  std::vector<Eigen::Vector3d> centers(n);
  for (int i = 0; i < n; ++i) centers[i] = poses[i].Center();
  std::vector<std::pair<double, int>> dist;
  for (int i = 0; i < n; ++i) {
    dist.clear();
    for (int j = 0; j < n; ++j) {
      if (j != i) dist.emplace_back((centers[i] - centers[j]).squaredNorm(), j);
    }
    const int kk = std::min<int>(k, static_cast<int>(dist.size()));
    std::partial_sort(dist.begin(), dist.begin() + kk, dist.end());
    for (int m = 0; m < kk; ++m) {
      const int j = dist[m].second;
      allowed[std::min(i, j)].push_back(static_cast<uint32_t>(std::max(i, j)));
    }
  }
  for (auto& a : allowed) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  return allowed;
}

}  // namespace salientgs
