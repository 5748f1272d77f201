// The bundle adjustment's pixel residual under COLMAP's SIMPLE_PINHOLE (3
// parameters: f, cx, cy), SIMPLE_RADIAL (4: + k1) and RADIAL (5: + k2), told
// apart by the parameter count, with two evaluations: a templated functor
// (AutoDiff; the reference) and a closed-form Jacobian (what the solver uses:
// several times cheaper per residual than dual numbers of 15 components).
//
// Blocks: pose = angle-axis (3) + translation (3) of cam_from_world; point =
// world xyz; camera = the model's parameters zero-padded to kCameraBlockSize
// (equal block sizes give Ceres a static Schur structure <2, 3, 6>).
// A fixed principal point keeps its slots in the camera block, with zero
// Jacobian columns (a zero column gets a zero LM step), so that one problem
// can be solved with it fixed and then free.
#pragma once

#include <cmath>
#include <limits>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Core>

namespace salientgs {

constexpr int kPoseBlockSize = 6;
constexpr int kCameraBlockSize = 6;

// The residual for AutoDiff (the reference of the tests).
template <int kNumParams>
struct ReprojectionFunctor {
  static_assert(kNumParams >= 3 && kNumParams <= 5, "SIMPLE_PINHOLE, SIMPLE_RADIAL or RADIAL");
  // fixed_principal_point: null = the camera block's (cx, cy).
  ReprojectionFunctor(const Eigen::Vector2d& observed, const double* fixed_principal_point)
      : observed(observed),
        fixed_pp(fixed_principal_point != nullptr),
        pp(fixed_pp ? Eigen::Vector2d(fixed_principal_point[0], fixed_principal_point[1]) : Eigen::Vector2d::Zero()) {}

  template <typename T>
  bool operator()(const T* pose, const T* xyz, const T* camera, T* residual) const {
    T p[3];
    ceres::AngleAxisRotatePoint(pose, xyz, p);
    p[0] += pose[3];
    p[1] += pose[4];
    p[2] += pose[5];
    const T u = p[0] / p[2], v = p[1] / p[2];
    T scale = T(1);
    if constexpr (kNumParams >= 4) {
      const T r2 = u * u + v * v;
      scale += camera[3] * r2;
      if constexpr (kNumParams >= 5) scale += camera[4] * r2 * r2;
    }
    const T cx = fixed_pp ? T(pp(0)) : camera[1];
    const T cy = fixed_pp ? T(pp(1)) : camera[2];
    residual[0] = camera[0] * u * scale + cx - T(observed(0));
    residual[1] = camera[0] * v * scale + cy - T(observed(1));
    return true;
  }

  Eigen::Vector2d observed;
  bool fixed_pp;
  Eigen::Vector2d pp;
};

// R(w) of an angle-axis w by Rodrigues, R = I + a [w]x + b [w]x^2, and the
// left Jacobian of SO(3), J_l(w) = I + b [w]x + c [w]x^2 (d (R X) / d w =
// -[R X]x J_l). Below theta = 1e-3 by their series (the closed forms cancel),
// below machine epsilon in theta^2 by the first order, as Ceres'
// AngleAxisRotatePoint. Computed once per pose where a pose serves many
// observations.
struct AngleAxisRotation {
  explicit AngleAxisRotation(const double* angle_axis) {
    const Eigen::Map<const Eigen::Vector3d> w(angle_axis);
    W << 0, -w(2), w(1), w(2), 0, -w(0), -w(1), w(0), 0;
    const double theta2 = w.squaredNorm();
    first_order = theta2 <= std::numeric_limits<double>::epsilon();
    double a;
    if (theta2 > 1e-6) {
      const double theta = std::sqrt(theta2), sin = std::sin(theta), cos = std::cos(theta);
      a = sin / theta;
      b = (1 - cos) / theta2;
      c = (theta - sin) / (theta2 * theta);
    } else if (!first_order) {
      a = 1 - theta2 / 6;
      b = 0.5 - theta2 / 24;
      c = 1.0 / 6 - theta2 / 120;
    } else {
      a = 1;
      b = c = 0;  // R = I + [w]x, whose exact derivative is -[X]x
    }
    W2 = W * W;
    R = Eigen::Matrix3d::Identity() + a * W + b * W2;
  }
  Eigen::Matrix3d LeftJacobian() const { return Eigen::Matrix3d::Identity() + b * W + c * W2; }
  // d (R X + t) / d w at the rotated point RX.
  Eigen::Matrix3d RotatedPointJacobian(const Eigen::Vector3d& X, const Eigen::Vector3d& RX) const {
    const Eigen::Vector3d& Y = first_order ? X : RX;
    Eigen::Matrix3d Yx;
    Yx << 0, -Y(2), Y(1), Y(2), 0, -Y(0), -Y(1), Y(0), 0;
    return -Yx * LeftJacobian();
  }

  Eigen::Matrix3d R, W, W2;
  double b = 0, c = 0;
  bool first_order = false;
};

// The pixel residual of an observation of the camera-frame point p under the
// camera parameters, with its derivatives.
template <int kNumParams>
struct CameraProjection {
  static_assert(kNumParams >= 3 && kNumParams <= 5, "SIMPLE_PINHOLE, SIMPLE_RADIAL or RADIAL");
  CameraProjection(const double* camera, const Eigen::Vector3d& p, const Eigen::Vector2d& observed)
      : camera(camera), iz(1.0 / p(2)), u(p(0) * iz), v(p(1) * iz), r2(u * u + v * v) {
    if constexpr (kNumParams >= 4) {
      scale += camera[3] * r2;
      dscale_dr2 = camera[3];
      if constexpr (kNumParams >= 5) {
        scale += camera[4] * r2 * r2;
        dscale_dr2 += 2 * camera[4] * r2;
      }
    }
    residual(0) = camera[0] * u * scale + camera[1] - observed(0);
    residual(1) = camera[0] * v * scale + camera[2] - observed(1);
  }
  // d residual / d p = d residual / d(u, v) * d(u, v) / d p.
  Eigen::Matrix<double, 2, 3> PointJacobian() const {
    Eigen::Matrix2d J_uv;
    J_uv << scale + 2 * u * u * dscale_dr2, 2 * u * v * dscale_dr2, 2 * u * v * dscale_dr2,
        scale + 2 * v * v * dscale_dr2;
    J_uv *= camera[0];
    Eigen::Matrix<double, 2, 3> J_uv_p;
    J_uv_p << iz, 0, -u * iz, 0, iz, -v * iz;
    return J_uv * J_uv_p;
  }
  // d residual / d camera block (zero padded; without the principal point columns when it is fixed).
  void CameraJacobian(bool principal_point_free, double* jacobian) const {
    Eigen::Map<Eigen::Matrix<double, 2, kCameraBlockSize, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J(0, 0) = u * scale;
    J(1, 0) = v * scale;
    if (principal_point_free) {
      J(0, 1) = 1;
      J(1, 2) = 1;
    }
    if constexpr (kNumParams >= 4) {
      const double f = camera[0];
      J(0, 3) = f * u * r2;
      J(1, 3) = f * v * r2;
      if constexpr (kNumParams >= 5) {
        J(0, 4) = f * u * r2 * r2;
        J(1, 4) = f * v * r2 * r2;
      }
    }
  }

  const double* camera;
  double iz, u, v, r2;
  double scale = 1, dscale_dr2 = 0;
  Eigen::Vector2d residual;
};

// The same residual with its closed-form Jacobian.
template <int kNumParams>
class AnalyticReprojectionCost : public ceres::SizedCostFunction<2, kPoseBlockSize, 3, kCameraBlockSize> {
 public:
  // principal_point_fixed: read at each evaluation (null = free); the
  // principal point is the camera block's (cx, cy) either way.
  AnalyticReprojectionCost(const Eigen::Vector2d& observed, const bool* principal_point_fixed = nullptr)
      : observed_(observed), principal_point_fixed_(principal_point_fixed) {}

  bool Evaluate(const double* const* parameters, double* residuals, double** jacobians) const override {
    const double* pose = parameters[0];
    const Eigen::Map<const Eigen::Vector3d> X(parameters[1]);
    const AngleAxisRotation rotation(pose);
    const Eigen::Vector3d RX = rotation.R * X;
    const CameraProjection<kNumParams> projection(parameters[2], RX + Eigen::Map<const Eigen::Vector3d>(pose + 3),
                                                  observed_);
    residuals[0] = projection.residual(0);
    residuals[1] = projection.residual(1);
    if (jacobians == nullptr) return true;
    if (jacobians[0] != nullptr || jacobians[1] != nullptr) {
      const Eigen::Matrix<double, 2, 3> J_p = projection.PointJacobian();
      if (jacobians[0] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, kPoseBlockSize, Eigen::RowMajor>> J(jacobians[0]);
        J.template leftCols<3>() = J_p * rotation.RotatedPointJacobian(X, RX);
        J.template rightCols<3>() = J_p;  // d p / d t = I
      }
      if (jacobians[1] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[1]);
        J = J_p * rotation.R;  // d p / d X = R
      }
    }
    if (jacobians[2] != nullptr) {
      projection.CameraJacobian(principal_point_fixed_ == nullptr || !*principal_point_fixed_, jacobians[2]);
    }
    return true;
  }

 private:
  Eigen::Vector2d observed_;
  const bool* principal_point_fixed_;
};

}  // namespace salientgs
