// Keypoints, descriptors, matches and two-view geometries as stored in COLMAP 3.8's database.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/io/types.h"

namespace salientgs {

// Keypoint with its affine shape (COLMAP's 6-column layout). Pixel coordinates,
// origin at the top-left corner (centre of the first pixel = 0.5, 0.5).
struct FeatureKeypoint {
  float x = 0, y = 0;
  float a11 = 1, a12 = 0, a21 = 0, a22 = 1;
  float ComputeScale() const { return 0.5f * (std::hypot(a11, a21) + std::hypot(a12, a22)); }
  float ComputeOrientation() const { return std::atan2(a21, a11); }
};
using FeatureKeypoints = std::vector<FeatureKeypoint>;

// One row per keypoint, 128 columns (COLMAP's RootSIFT scaled to ~512 L2 norm).
using FeatureDescriptors = Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct FeatureMatch {
  point2D_t point2D_idx1 = 0;  // keypoint index in the first image
  point2D_t point2D_idx2 = 0;  // keypoint index in the second image
};
using FeatureMatches = std::vector<FeatureMatch>;

// two_view_geometries.config codes (colmap_interface.md section 5.4).
enum class TwoViewGeometryConfig : int {
  kUndefined = 0,
  kDegenerate = 1,
  kCalibrated = 2,
  kUncalibrated = 3,
  kPlanar = 4,
  kPanoramic = 5,
  kPlanarOrPanoramic = 6,
  kWatermark = 7,
  kMultiple = 8,
};

struct TwoViewGeometry {
  TwoViewGeometryConfig config = TwoViewGeometryConfig::kUndefined;
  FeatureMatches inlier_matches;
  // x2^T F x1 = 0 in pixels; E in normalised coordinates; x2 ~ H x1.
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  // Pose of camera 2 relative to camera 1 (zeros unless compute_relative_pose).
  Eigen::Vector4d qvec = Eigen::Vector4d::Zero();
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();

  // The same geometry seen from (image 2, image 1): matches swapped, F and E
  // transposed, H inverted, relative pose inverted.
  TwoViewGeometry Inverse() const;
};

}  // namespace salientgs
