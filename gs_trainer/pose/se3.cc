#include "gs_trainer/pose/se3.h"

#include <cmath>

#include <Eigen/Geometry>

namespace salientgs {

Rigid3d ExpSe3(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), omega = xi.tail<3>();
  const double theta = omega.norm();
  Eigen::Matrix3d K;
  K << 0, -omega.z(), omega.y(), omega.z(), 0, -omega.x(), -omega.y(), omega.x(), 0;
  // Taylor terms below 1e-4 rad: the closed forms lose digits there.
  const double a = theta < 1e-4 ? 0.5 - theta * theta / 24 : (1 - std::cos(theta)) / (theta * theta);
  const double b = theta < 1e-4 ? 1.0 / 6 - theta * theta / 120 : (theta - std::sin(theta)) / (theta * theta * theta);
  const Eigen::Matrix3d V = Eigen::Matrix3d::Identity() + a * K + b * K * K;
  const Eigen::Quaterniond q =
      theta < 1e-12 ? Eigen::Quaterniond::Identity() : Eigen::Quaterniond(Eigen::AngleAxisd(theta, omega / theta));
  return Rigid3d(q, V * rho);
}

Vector6d ViewMatrixGradientToTangent(const std::array<float, 16>& v_viewmat, const Rigid3d& cam_from_world) {
  const Eigen::Matrix<double, 3, 4> W = cam_from_world.ToMatrix();
  Eigen::Matrix<double, 3, 4> G;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) G(r, c) = v_viewmat[r * 4 + c];
  // dW = [omega]x W + [0 | rho]: dL = <G, [omega]x W> + G.col(3) . rho, and
  // <G, [omega]x W> = <[omega]x, G W^T> picks the antisymmetric part of M = G W^T.
  const Eigen::Matrix3d M = G * W.transpose();
  Vector6d g;
  g.head<3>() = G.col(3);
  g(3) = M(2, 1) - M(1, 2);
  g(4) = M(0, 2) - M(2, 0);
  g(5) = M(1, 0) - M(0, 1);
  return g;
}

}  // namespace salientgs
