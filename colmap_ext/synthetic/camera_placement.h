// Camera placement helpers shared by the synthetic generators: look-at poses
// in COLMAP's convention (x right, y down, z forward; cam_from_world).
#pragma once

#include <Eigen/Core>

#include "colmap_ext/io/rigid3.h"

namespace salientgs {

// The cam_from_world pose of a camera at `center` looking at `target`.
// `up` is the world direction that appears upwards in the image (-y of the
// camera); it must not be parallel to the viewing direction (throws).
Rigid3d LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target,
               const Eigen::Vector3d& up = Eigen::Vector3d(0, 0, 1));

// Fundamental matrix of the pinhole parts: x2^T F x1 = 0 in pixels for images
// 1 and 2 with calibration matrices K1, K2 and poses cam1/cam2_from_world.
// Normalised to unit Frobenius norm.
Eigen::Matrix3d FundamentalFromPoses(const Eigen::Matrix3d& K1, const Rigid3d& cam1_from_world,
                                     const Eigen::Matrix3d& K2, const Rigid3d& cam2_from_world);
// Essential matrix E = [t]x R of cam2_from_cam1 (unit translation), so that
// x2^T E x1 = 0 for normalised coordinates. Zero when the centres coincide.
Eigen::Matrix3d EssentialFromPoses(const Rigid3d& cam1_from_world, const Rigid3d& cam2_from_world);

}  // namespace salientgs
