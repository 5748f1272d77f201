#include "colmap_ext/global_sfm/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace salientgs {

double RotationAngle(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  // acos is ill-conditioned near 0: use the skew part as well.
  const double s = 0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1)).norm();
  return std::atan2(s, c);
}

Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Eigen::Matrix3d RotationExp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity() + Skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

std::array<RelativePoseCandidate, 4> DecomposeEssentialMatrix(const Eigen::Matrix3d& E) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  Eigen::Matrix3d Vt = svd.matrixV().transpose();
  if (U.determinant() < 0) U.col(2) *= -1;
  if (Vt.determinant() < 0) Vt.row(2) *= -1;
  Eigen::Matrix3d W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d R1 = U * W * Vt;
  const Eigen::Matrix3d R2 = U * W.transpose() * Vt;
  const Eigen::Vector3d t = U.col(2).normalized();
  return {{{R1, t}, {R2, t}, {R1, -t}, {R2, -t}}};
}

namespace {

double OppositeOfMinor(const Eigen::Matrix3d& m, int row, int col) {
  const int col1 = col == 0 ? 1 : 0;
  const int col2 = col == 2 ? 1 : 2;
  const int row1 = row == 0 ? 1 : 0;
  const int row2 = row == 2 ? 1 : 2;
  return m(row1, col2) * m(row2, col1) - m(row1, col1) * m(row2, col2);
}

double SignOf(double x) { return x >= 0 ? 1.0 : -1.0; }

}  // namespace

std::vector<RelativePoseCandidate> DecomposeHomographyMatrix(const Eigen::Matrix3d& H_in) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H_in);
  const Eigen::Vector3d sv = svd.singularValues();
  // Rank / conditioning gate (first_order_sfm.md section 4).
  if (sv(2) <= 1e-12 * sv(0) || sv(0) / sv(2) >= 1e3) return {};
  Eigen::Matrix3d H = H_in / sv(1);
  if (H.determinant() < 0) H = -H;
  const Eigen::Matrix3d S = H.transpose() * H - Eigen::Matrix3d::Identity();
  if (S.cwiseAbs().maxCoeff() < 5e-3) return {{ProjectToRotation(H), Eigen::Vector3d::Zero()}};

  const double M00 = std::max(0.0, OppositeOfMinor(S, 0, 0));
  const double M11 = std::max(0.0, OppositeOfMinor(S, 1, 1));
  const double M22 = std::max(0.0, OppositeOfMinor(S, 2, 2));
  const double rtM00 = std::sqrt(M00), rtM11 = std::sqrt(M11), rtM22 = std::sqrt(M22);
  const double e12 = SignOf(OppositeOfMinor(S, 1, 2));
  const double e02 = SignOf(OppositeOfMinor(S, 0, 2));
  const double e01 = SignOf(OppositeOfMinor(S, 0, 1));
  int idx = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(S(k, k)) > std::abs(S(idx, idx))) idx = k;
  }
  Eigen::Vector3d np1, np2;
  if (idx == 0) {
    np1 << S(0, 0), S(0, 1) + rtM22, S(0, 2) + e12 * rtM11;
    np2 << S(0, 0), S(0, 1) - rtM22, S(0, 2) - e12 * rtM11;
  } else if (idx == 1) {
    np1 << S(0, 1) + rtM22, S(1, 1), S(1, 2) - e02 * rtM00;
    np2 << S(0, 1) - rtM22, S(1, 1), S(1, 2) + e02 * rtM00;
  } else {
    np1 << S(0, 2) + e01 * rtM11, S(1, 2) + rtM00, S(2, 2);
    np2 << S(0, 2) - e01 * rtM11, S(1, 2) - rtM00, S(2, 2);
  }
  const double trace = S.trace();
  const double nu = 2.0 * std::sqrt(std::max(0.0, 1.0 + trace - M00 - M11 - M22));
  if (nu < 1e-12) return {};
  const double esii = SignOf(S(idx, idx));
  const double r = std::sqrt(std::max(0.0, 2 + trace + nu));
  const double n_t = std::sqrt(std::max(0.0, 2 + trace - nu));
  const Eigen::Vector3d n1 = np1.normalized();
  const Eigen::Vector3d n2 = np2.normalized();
  const Eigen::Vector3d t1_star = 0.5 * n_t * (esii * r * n2 - n_t * n1);
  const Eigen::Vector3d t2_star = 0.5 * n_t * (esii * r * n1 - n_t * n2);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R1 = ProjectToRotation(H * (I - (2.0 / nu) * t1_star * n1.transpose()));
  const Eigen::Matrix3d R2 = ProjectToRotation(H * (I - (2.0 / nu) * t2_star * n2.transpose()));
  const Eigen::Vector3d t1 = (R1 * t1_star).normalized();
  const Eigen::Vector3d t2 = (R2 * t2_star).normalized();
  return {{R1, t1}, {R1, -t1}, {R2, t2}, {R2, -t2}};
}

Eigen::Matrix<double, 9, 1> SmallestEigenvector9(const Eigen::Matrix<double, 9, 9>& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(A);
  return eig.eigenvectors().col(0).normalized();
}

Eigen::Matrix<double, 9, 1> SmallestEigenvector9(const EpipolarRows& rows, const Eigen::VectorXd& row_scales,
                                                 const Eigen::Matrix<double, 9, 1>* guess) {
  // Only the lower triangle of rows^T rows is accumulated (a symmetric rank
  // update: half the products of the full one, which dominated the F re-fits).
  Eigen::Matrix<double, 9, 9> A = Eigen::Matrix<double, 9, 9>::Zero();
  if (row_scales.size() == 0) {
    A.selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
  } else {
    const EpipolarRows scaled = row_scales.asDiagonal() * rows;
    A.selfadjointView<Eigen::Lower>().rankUpdate(scaled.transpose());
  }
  A.triangularView<Eigen::StrictlyUpper>() = A.transpose();
  if (guess != nullptr && guess->norm() > 0) {
    // Inverse iteration converges by lambda_1 / lambda_2 per step, fast for a
    // well-determined F. Accepted once the residual |A x - rho x| is at
    // rounding level (the eigen solver's own accuracy), else the full solve.
    const Eigen::LDLT<Eigen::Matrix<double, 9, 9>> ldlt(A);
    const double tolerance = 1e-12 * A.norm();
    if (ldlt.info() == Eigen::Success) {
      Eigen::Matrix<double, 9, 1> x = guess->normalized();
      for (int it = 0; it < 4; ++it) {
        x = ldlt.solve(x);
        if (!x.allFinite() || x.norm() == 0) break;
        x.normalize();
        const Eigen::Matrix<double, 9, 1> Ax = A * x;
        if (it > 0 && (Ax - x.dot(Ax) * x).norm() <= tolerance) return x;
      }
    }
  }
  return SmallestEigenvector9(A);
}

Eigen::Matrix3d HartleyNormalization(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= std::max<size_t>(1, points.size());
  double mean_dist = 0;
  for (const auto& p : points) mean_dist += (p - centroid).norm();
  mean_dist /= std::max<size_t>(1, points.size());
  const double s = mean_dist > 1e-12 ? std::sqrt(2.0) / mean_dist : 1.0;
  Eigen::Matrix3d T;
  T << s, 0, -s * centroid(0), 0, s, -s * centroid(1), 0, 0, 1;
  return T;
}

Eigen::Matrix3d FitFundamentalMatrixIrls(const std::vector<Eigen::Vector2d>& points1,
                                         const std::vector<Eigen::Vector2d>& points2,
                                         const Eigen::Matrix3d& initial, int num_iterations) {
  const Eigen::Matrix3d T1 = HartleyNormalization(points1);
  const Eigen::Matrix3d T2 = HartleyNormalization(points2);
  const size_t n = points1.size();
  EpipolarRows rows(n, 9);
  for (size_t k = 0; k < n; ++k) {
    rows.row(k) = EpipolarRow(T1 * points1[k].homogeneous(), T2 * points2[k].homogeneous()).transpose();
  }
  // F_norm = T2^-T F T1^-1.
  Eigen::Matrix3d Fn = T2.inverse().transpose() * initial * T1.inverse();
  bool have_estimate = Fn.norm() > 0 && Fn.allFinite();
  Eigen::Matrix<double, 9, 1> f;
  if (have_estimate) f << Fn(0, 0), Fn(0, 1), Fn(0, 2), Fn(1, 0), Fn(1, 1), Fn(1, 2), Fn(2, 0), Fn(2, 1), Fn(2, 2);
  const int iterations = have_estimate ? num_iterations : num_iterations + 1;
  Eigen::VectorXd scales;
  for (int it = 0; it < iterations; ++it) {
    if (have_estimate) {
      // Row scale 1/(sqrt|r| + 1e-4): an approximate L1 fit of the algebraic residual.
      f.normalize();
      scales = ((rows * f).cwiseAbs().cwiseSqrt().array() + 1e-4).inverse().matrix();
    }
    f = SmallestEigenvector9(rows, scales, have_estimate ? &f : nullptr);
    have_estimate = true;
  }
  const Eigen::Matrix3d F = T2.transpose() * MatrixFromRowMajor9(f) * T1;
  return F / F.norm();
}

Eigen::Matrix3d FitHomographyIrls(const std::vector<Eigen::Vector2d>& points1,
                                  const std::vector<Eigen::Vector2d>& points2,
                                  const Eigen::Matrix3d& initial, int num_iterations) {
  const Eigen::Matrix3d T1 = HartleyNormalization(points1);
  const Eigen::Matrix3d T2 = HartleyNormalization(points2);
  const size_t n = points1.size();
  std::vector<Eigen::Vector3d> p1(n), p2(n);
  for (size_t k = 0; k < n; ++k) {
    p1[k] = T1 * points1[k].homogeneous();
    p2[k] = T2 * points2[k].homogeneous();
  }
  Eigen::Matrix3d Hn = T2 * initial * T1.inverse();
  bool have_estimate = Hn.norm() > 0 && Hn.allFinite();
  std::vector<double> transfer(n);
  for (int it = 0; it < num_iterations + (have_estimate ? 0 : 1); ++it) {
    double gate = std::numeric_limits<double>::infinity();
    if (have_estimate) {
      Hn /= Hn.norm();
      for (size_t k = 0; k < n; ++k) {
        const Eigen::Vector3d q = Hn * p1[k];
        transfer[k] = std::abs(q(2)) > 1e-12 ? (q.hnormalized() - p2[k].hnormalized()).norm()
                                             : std::numeric_limits<double>::infinity();
      }
      std::vector<double> sorted = transfer;
      std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
      gate = 3.0 * sorted[n / 2];
    }
    Eigen::Matrix<double, 9, 9> A = Eigen::Matrix<double, 9, 9>::Zero();
    for (size_t k = 0; k < n; ++k) {
      if (have_estimate && !(transfer[k] <= gate)) continue;
      const Eigen::Vector3d& x = p1[k];
      const Eigen::Vector3d& y = p2[k];
      Eigen::Matrix<double, 9, 1> r1, r2;
      r1 << 0, 0, 0, -y(2) * x(0), -y(2) * x(1), -y(2) * x(2), y(1) * x(0), y(1) * x(1), y(1) * x(2);
      r2 << y(2) * x(0), y(2) * x(1), y(2) * x(2), 0, 0, 0, -y(0) * x(0), -y(0) * x(1), -y(0) * x(2);
      double w1 = 1, w2 = 1;
      if (have_estimate) {
        Eigen::Matrix<double, 9, 1> h;
        h << Hn(0, 0), Hn(0, 1), Hn(0, 2), Hn(1, 0), Hn(1, 1), Hn(1, 2), Hn(2, 0), Hn(2, 1), Hn(2, 2);
        w1 = 1.0 / (std::sqrt(std::abs(r1.dot(h))) + 1e-4);
        w2 = 1.0 / (std::sqrt(std::abs(r2.dot(h))) + 1e-4);
      }
      A.selfadjointView<Eigen::Lower>().rankUpdate(r1, w1 * w1);
      A.selfadjointView<Eigen::Lower>().rankUpdate(r2, w2 * w2);
    }
    A = A.selfadjointView<Eigen::Lower>();
    Hn = MatrixFromRowMajor9(SmallestEigenvector9(A));
    have_estimate = true;
  }
  const Eigen::Matrix3d H = T2.inverse() * Hn * T1;
  return H / H.norm();
}

}  // namespace salientgs
