#include "colmap_ext/synthetic/camera_placement.h"

#include "colmap_ext/util/logging.h"

namespace salientgs {

Rigid3d LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target,
               const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = target - center;
  THROW_CHECK_MSG(forward.norm() > 1e-12, "LookAt: camera centre equals the target");
  const Eigen::Vector3d z = forward.normalized();
  Eigen::Vector3d x = z.cross(up);
  THROW_CHECK_MSG(x.norm() > 1e-9 * up.norm(), "LookAt: `up` is parallel to the viewing direction");
  x.normalize();
  // y = z x x points "down" in the image when `up` points up in the world.
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;  // rows: camera axes in world coordinates = R_cam_from_world
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  const Eigen::Quaterniond q(R);
  return Rigid3d(q.normalized(), -(R * center));
}

static Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v(2), v(1), v(2), 0, -v(0), -v(1), v(0), 0;
  return m;
}

Eigen::Matrix3d EssentialFromPoses(const Rigid3d& cam1_from_world, const Rigid3d& cam2_from_world) {
  const Rigid3d cam2_from_cam1 = cam2_from_world * cam1_from_world.Inverse();
  const Eigen::Vector3d t = cam2_from_cam1.translation;
  if (t.norm() < 1e-15) return Eigen::Matrix3d::Zero();
  return Skew(t.normalized()) * cam2_from_cam1.rotation.toRotationMatrix();
}

Eigen::Matrix3d FundamentalFromPoses(const Eigen::Matrix3d& K1, const Rigid3d& cam1_from_world,
                                     const Eigen::Matrix3d& K2, const Rigid3d& cam2_from_world) {
  const Eigen::Matrix3d E = EssentialFromPoses(cam1_from_world, cam2_from_world);
  Eigen::Matrix3d F = K2.inverse().transpose() * E * K1.inverse();
  const double norm = F.norm();
  if (norm > 0) F /= norm;
  return F;
}

}  // namespace salientgs
