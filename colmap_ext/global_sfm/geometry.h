// Small fixed-size geometry shared by the mapper's stages.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace salientgs {

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v(2), v(1), v(2), 0, -v(0), -v(1), v(0), 0;
  return m;
}

// Angle of a rotation matrix in radians (clamped, safe near 0 and pi).
double RotationAngle(const Eigen::Matrix3d& R);
// Nearest rotation (SVD projection, det +1).
Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& M);
// so(3) log / exp as axis * angle.
Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R);
Eigen::Matrix3d RotationExp(const Eigen::Vector3d& w);

// Ray cheirality without triangulation (first_order_sfm.md section 4): do the
// rays R x1 (from centre 1) and x2 meet in front of both cameras, with
// translation t = centre 1 seen from camera 2?
inline bool RaysCheiral(const Eigen::Vector3d& r1, const Eigen::Vector3d& r2,
                        const Eigen::Vector3d& t) {
  const Eigen::Vector3d n1 = r1.cross(t);
  const Eigen::Vector3d n2 = r2.cross(t);
  const Eigen::Vector3d n3 = r1.cross(r2);
  return n1.dot(n2) > 0 && n1.dot(n3) > 0 && n2.dot(n3) > 0;
}

struct RelativePoseCandidate {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;  // unit
};
// The four (R, t) of an essential matrix.
std::array<RelativePoseCandidate, 4> DecomposeEssentialMatrix(const Eigen::Matrix3d& E);
// Homography between calibrated views (x2 ~ H x1) -> up to four (R, t) with
// both cameras on the same side of the plane (Malis-Vargas style, as COLMAP).
// Pure rotations give one candidate with t = 0. Empty when H is degenerate.
std::vector<RelativePoseCandidate> DecomposeHomographyMatrix(const Eigen::Matrix3d& H);

// Smallest-eigenvalue eigenvector of a symmetric 9x9 matrix (unit norm).
Eigen::Matrix<double, 9, 1> SmallestEigenvector9(const Eigen::Matrix<double, 9, 9>& A);
// Rows a_k^T of an n x 9 design matrix (column-major, so the products below
// run as blocked matrix products: a loop of 9x9 rank-one updates per match cost
// more than the eigen solves in the per-pair F fits).
using EpipolarRows = Eigen::Matrix<double, Eigen::Dynamic, 9>;
// Smallest eigenvector of sum_k s_k^2 a_k a_k^T (s = row_scales; empty: all 1).
// With a guess (an IRLS step's previous solution) by inverse iteration, checked
// by its residual and otherwise left to the full eigen solver, which cost most
// of the F re-fits.
Eigen::Matrix<double, 9, 1> SmallestEigenvector9(const EpipolarRows& rows, const Eigen::VectorXd& row_scales,
                                                 const Eigen::Matrix<double, 9, 1>* guess = nullptr);
// Row-major vec of x2 x1^T: a^T vec(F) = x2^T F x1.
inline Eigen::Matrix<double, 9, 1> EpipolarRow(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2) {
  Eigen::Matrix<double, 9, 1> a;
  a << x2(0) * x1(0), x2(0) * x1(1), x2(0) * x1(2), x2(1) * x1(0), x2(1) * x1(1), x2(1) * x1(2),
      x2(2) * x1(0), x2(2) * x1(1), x2(2) * x1(2);
  return a;
}
inline Eigen::Matrix3d MatrixFromRowMajor9(const Eigen::Matrix<double, 9, 1>& f) {
  Eigen::Matrix3d F;
  F << f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7), f(8);
  return F;
}

// Hartley normalisation: centroid to the origin, mean distance sqrt(2).
Eigen::Matrix3d HartleyNormalization(const std::vector<Eigen::Vector2d>& points);

// Fundamental matrix by IRLS on the algebraic residual (an L1 fit), Hartley
// normalised, starting from `initial` (zero = plain linear fit). x2^T F x1 = 0.
Eigen::Matrix3d FitFundamentalMatrixIrls(const std::vector<Eigen::Vector2d>& points1,
                                         const std::vector<Eigen::Vector2d>& points2,
                                         const Eigen::Matrix3d& initial, int num_iterations);
// Homography by IRLS DLT with a 3 x median transfer-error gate (x2 ~ H x1).
Eigen::Matrix3d FitHomographyIrls(const std::vector<Eigen::Vector2d>& points1,
                                  const std::vector<Eigen::Vector2d>& points2,
                                  const Eigen::Matrix3d& initial, int num_iterations);

}  // namespace salientgs
