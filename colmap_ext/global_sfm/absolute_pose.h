// Calibrated absolute pose (camera resection) from 2D-3D correspondences:
// a minimal three-point solver, RANSAC around it and a Gauss-Newton refinement
// of the reprojection error. Used to register the images the global stages
// left out (resection.h).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/io/rigid3.h"

namespace salientgs {

// Poses are cam_from_world, as the model's images: x_cam = pose * X
// (rotation * X + translation, a unit quaternion).

// Every pose (up to four) that puts the world points X[k] on the rays of the
// unit bearings f[k] in front of the camera. Empty for degenerate input
// (coincident or collinear points).
std::vector<Rigid3d> SolveP3P(const std::array<Eigen::Vector3d, 3>& bearings,
                              const std::array<Eigen::Vector3d, 3>& points);

struct AbsolutePoseRansacOptions {
  // Inlier threshold on the reprojection error in normalised image
  // coordinates (pixels / focal length).
  double max_error = 0.01;
  double confidence = 0.9999;
  int min_num_trials = 100;
  int max_num_trials = 10000;
  int num_refinement_rounds = 3;  // refine on the inliers, re-select them, repeat
  // Cauchy loss scale of the refinement (normalised units; 0 = least squares):
  // a wide RANSAC threshold lets in wrong correspondences near the right ones.
  double refinement_loss_scale = 0.0;
  uint32_t seed = 0;
};

struct AbsolutePoseRansacResult {
  bool success = false;
  Rigid3d pose;  // cam_from_world
  std::vector<char> inliers;  // per correspondence, of the refined pose
  int num_inliers = 0;
  int num_trials = 0;
};

// Normalised reprojection error of one correspondence (infinite behind the camera).
double NormalizedReprojectionError(const Rigid3d& pose, const Eigen::Vector2d& normalized,
                                   const Eigen::Vector3d& point);

// normalized[k] (x/z, y/z of the undistorted ray) sees points[k]. Needs >= 4
// correspondences (three to solve, the rest to choose).
AbsolutePoseRansacResult EstimateAbsolutePose(const AbsolutePoseRansacOptions& options,
                                              const std::vector<Eigen::Vector2d>& normalized,
                                              const std::vector<Eigen::Vector3d>& points);

// Gauss-Newton (Levenberg-damped, IRLS under a Cauchy loss of scale loss_scale
// when > 0) on the normalised reprojection error of the correspondences with
// mask[k] set; returns false when fewer than 4 are set.
bool RefineAbsolutePose(const std::vector<Eigen::Vector2d>& normalized, const std::vector<Eigen::Vector3d>& points,
                        const std::vector<char>& mask, int num_iterations, double loss_scale, Rigid3d* pose);

}  // namespace salientgs
