// Tangent-space pose corrections of joint pose refinement. A pose
// W = cam_from_world is corrected on the left, W' = exp(xi^) W, with
// xi = (rho, omega): the camera-frame perturbation x_c' = x_c + rho + omega x x_c
// to first order, so d x_c / d xi = [I | -[x_c]x] (gaussian_splatting.md section 10).
#pragma once

#include <array>

#include <Eigen/Core>

#include "colmap_ext/io/rigid3.h"

namespace salientgs {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// exp of se(3), xi = (rho, omega): rotation exp([omega]x), translation V(omega) rho.
Rigid3d ExpSe3(const Vector6d& xi);

// dL/dxi at xi = 0 of L(exp(xi^) W), from dL/dW given as the row-major 4x4
// gradient of [R t; 0 1] (the backend's view-matrix gradient; row 3 ignored).
Vector6d ViewMatrixGradientToTangent(const std::array<float, 16>& v_viewmat, const Rigid3d& cam_from_world);

}  // namespace salientgs
