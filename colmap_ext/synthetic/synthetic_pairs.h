// Internal to the database generator (synthetic_database.cc): one image's
// observations, outlier injection and k-nearest-camera pair selection.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/io/rigid3.h"
#include "colmap_ext/synthetic/synthetic_database.h"

namespace salientgs {

struct SyntheticObservation {
  uint32_t point_idx = 0;
  Eigen::Vector2d keypoint;     // distorted projection + noise (what the database holds)
  Eigen::Vector3d undistorted;  // the keypoint undistorted with the true camera, homogeneous pixels
  double noise = 0;             // |noise| in pixels
};

// Re-points a random subset of the pair's second keypoints: a binomial number
// to a wrong keypoint near the true epipolar line (F_true, undistorted pixels),
// another to a random keypoint; flags them in pair->is_outlier.
void InjectOutliers(const SyntheticDatabaseOptions& options, const Eigen::Matrix3d& F_true,
                    const std::vector<SyntheticObservation>& obs1, const std::vector<SyntheticObservation>& obs2,
                    std::mt19937_64* rng, SyntheticVerifiedPair* pair);

// allowed[i] = sorted j > i that may pair with i: j among i's k nearest
// camera centres or i among j's.
std::vector<std::vector<uint32_t>> NearestCameraPairs(const std::vector<Rigid3d>& poses, int k);

}  // namespace salientgs
