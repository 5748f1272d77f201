#include "colmap_ext/global_sfm/absolute_pose.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "colmap_ext/global_sfm/geometry.h"

namespace salientgs {

namespace {

// Polynomials as ascending coefficient vectors.
using Poly = std::vector<double>;

Poly Multiply(const Poly& a, const Poly& b) {
  Poly c(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  }
  return c;
}

Poly Add(Poly a, const Poly& b, double scale_b) {
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (size_t i = 0; i < b.size(); ++i) a[i] += scale_b * b[i];
  return a;
}

double Evaluate(const Poly& p, double x) {
  double v = 0;
  for (size_t i = p.size(); i-- > 0;) v = v * x + p[i];
  return v;
}

// Real roots, from the companion matrix, each polished by Newton steps.
std::vector<double> RealRoots(Poly p) {
  double scale = 0;
  for (double c : p) scale = std::max(scale, std::abs(c));
  if (scale == 0) return {};
  while (p.size() > 1 && std::abs(p.back()) < 1e-12 * scale) p.pop_back();
  const int degree = static_cast<int>(p.size()) - 1;
  if (degree < 1) return {};
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(degree, degree);
  for (int i = 0; i < degree; ++i) companion(0, i) = -p[degree - 1 - i] / p[degree];
  for (int i = 1; i < degree; ++i) companion(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> solver(companion, /*computeEigenvectors=*/false);
  Poly derivative(degree);
  for (int i = 1; i <= degree; ++i) derivative[i - 1] = i * p[i];
  std::vector<double> roots;
  for (int i = 0; i < degree; ++i) {
    const std::complex<double> z = solver.eigenvalues()(i);
    if (std::abs(z.imag()) > 1e-6 * (1.0 + std::abs(z.real()))) continue;
    double x = z.real();
    for (int it = 0; it < 3; ++it) {
      const double d = Evaluate(derivative, x);
      if (d == 0) break;
      x -= Evaluate(p, x) / d;
    }
    roots.push_back(x);
  }
  return roots;
}

// The transform with q[k] = R p[k] + t for three point pairs (Kabsch): R from
// the SVD, turned into the pose's quaternion once.
Rigid3d AlignPoints(const std::array<Eigen::Vector3d, 3>& p, const std::array<Eigen::Vector3d, 3>& q) {
  const Eigen::Vector3d pc = (p[0] + p[1] + p[2]) / 3.0;
  const Eigen::Vector3d qc = (q[0] + q[1] + q[2]) / 3.0;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) h += (q[k] - qc) * (p[k] - pc).transpose();
  const Eigen::Matrix3d rotation = ProjectToRotation(h);
  return Rigid3d(Eigen::Quaterniond(rotation).normalized(), qc - rotation * pc);
}

// exp([w]x) as a unit quaternion.
Eigen::Quaterniond QuaternionExp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Quaterniond(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle));
}

// The loops over correspondences apply a pose's rotation as a matrix,
// expanded once per pose.
double ReprojectionError(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation,
                         const Eigen::Vector2d& normalized, const Eigen::Vector3d& point) {
  const Eigen::Vector3d x = rotation * point + translation;
  if (x.z() <= 1e-12 * x.norm()) return std::numeric_limits<double>::infinity();
  return (x.head<2>() / x.z() - normalized).norm();
}

}  // namespace

// Law of cosines on the three rays: with depths d1, d2 = x d1, d3 = y d1,
//   d1^2 K(x) = D12^2,  d1^2 (1 + y^2 - 2 y c13) = D13^2,  d1^2 (x^2 + y^2 - 2 x y c23) = D23^2,
// K(x) = 1 + x^2 - 2 x c12. Eliminating d1 leaves two conics in (x, y); their
// difference is linear in y, so y = N(x) / M(x), and substituting it into the
// first conic gives a quartic in x.
std::vector<Rigid3d> SolveP3P(const std::array<Eigen::Vector3d, 3>& bearings,
                              const std::array<Eigen::Vector3d, 3>& points) {
  std::array<Eigen::Vector3d, 3> f;
  for (int k = 0; k < 3; ++k) f[k] = bearings[k].normalized();
  const double c12 = f[0].dot(f[1]), c13 = f[0].dot(f[2]), c23 = f[1].dot(f[2]);
  const double d12_raw = (points[0] - points[1]).squaredNorm();
  if (!(d12_raw > 0)) return {};
  // Collinear points fix no roll about their line.
  if ((points[1] - points[0]).cross(points[2] - points[0]).squaredNorm() <= 1e-20 * d12_raw * d12_raw) return {};
  // Scale-free: distances relative to D12.
  const double a = 1.0;
  const double b = (points[0] - points[2]).squaredNorm() / d12_raw;  // D13^2
  const double c = (points[1] - points[2]).squaredNorm() / d12_raw;  // D23^2
  if (!(b > 0) || !(c > 0)) return {};
  const Poly k_poly = {1.0, -2.0 * c12, 1.0};
  const Poly n_poly = Add({-a, 0.0, a}, k_poly, b - c);
  const Poly m_poly = {-2.0 * a * c13, 2.0 * a * c23};
  // a N^2 - 2 a c13 N M + (a - b K) M^2
  Poly quartic = Multiply(n_poly, n_poly);
  for (double& v : quartic) v *= a;
  quartic = Add(quartic, Multiply(n_poly, m_poly), -2.0 * a * c13);
  quartic = Add(quartic, Multiply(Add({a}, k_poly, -b), Multiply(m_poly, m_poly)), 1.0);

  std::vector<Rigid3d> poses;
  for (double x : RealRoots(quartic)) {
    const double m = Evaluate(m_poly, x);
    const double k = Evaluate(k_poly, x);
    if (x <= 0 || std::abs(m) < 1e-12 || k <= 0) continue;
    const double y = Evaluate(n_poly, x) / m;
    if (y <= 0) continue;
    // The three equations must hold (the elimination may add roots).
    const double d1_sq = a / k;
    const double e2 = d1_sq * (1 + y * y - 2 * y * c13) - b;
    const double e3 = d1_sq * (x * x + y * y - 2 * x * y * c23) - c;
    if (std::abs(e2) > 1e-6 * (1 + b) || std::abs(e3) > 1e-6 * (1 + c)) continue;
    const double d1 = std::sqrt(d1_sq * d12_raw);
    const std::array<Eigen::Vector3d, 3> in_camera = {d1 * f[0], x * d1 * f[1], y * d1 * f[2]};
    poses.push_back(AlignPoints(points, in_camera));
  }
  return poses;
}

double NormalizedReprojectionError(const Rigid3d& pose, const Eigen::Vector2d& normalized,
                                   const Eigen::Vector3d& point) {
  return ReprojectionError(pose.rotation.toRotationMatrix(), pose.translation, normalized, point);
}

bool RefineAbsolutePose(const std::vector<Eigen::Vector2d>& normalized, const std::vector<Eigen::Vector3d>& points,
                        const std::vector<char>& mask, int num_iterations, double loss_scale, Rigid3d* pose) {
  // Cauchy: rho(r^2) = s^2 log(1 + r^2 / s^2), IRLS weight 1 / (1 + r^2 / s^2).
  const double s2 = loss_scale * loss_scale;
  auto rho = [&](double r2) { return s2 > 0 ? s2 * std::log1p(r2 / s2) : r2; };
  auto weight = [&](double r2) { return s2 > 0 ? 1.0 / (1.0 + r2 / s2) : 1.0; };
  int count = 0;
  for (char m : mask) count += m ? 1 : 0;
  if (count < 4) return false;
  auto cost = [&](const Rigid3d& p) {
    const Eigen::Matrix3d rotation = p.rotation.toRotationMatrix();
    double sum = 0;
    for (size_t k = 0; k < points.size(); ++k) {
      if (!mask[k]) continue;
      const Eigen::Vector3d x = rotation * points[k] + p.translation;
      if (x.z() <= 0) return std::numeric_limits<double>::infinity();
      sum += rho((x.head<2>() / x.z() - normalized[k]).squaredNorm());
    }
    return sum;
  };
  double current = cost(*pose);
  double lambda = 1e-4;
  for (int it = 0; it < num_iterations; ++it) {
    // Left perturbation: x' = exp(w) x + v, i.e. pose' = (exp(w), v) * pose.
    const Eigen::Matrix3d rotation = pose->rotation.toRotationMatrix();
    Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> jtr = Eigen::Matrix<double, 6, 1>::Zero();
    for (size_t k = 0; k < points.size(); ++k) {
      if (!mask[k]) continue;
      const Eigen::Vector3d x = rotation * points[k] + pose->translation;
      const double iz = 1.0 / x.z();
      const Eigen::Vector2d r = x.head<2>() * iz - normalized[k];
      Eigen::Matrix<double, 2, 3> dproj;
      dproj << iz, 0, -x.x() * iz * iz, 0, iz, -x.y() * iz * iz;
      Eigen::Matrix<double, 2, 6> j;
      j.leftCols<3>() = -dproj * Skew(x);
      j.rightCols<3>() = dproj;
      const double w = weight(r.squaredNorm());
      jtj += w * j.transpose() * j;
      jtr += w * j.transpose() * r;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Eigen::Matrix<double, 6, 6> a = jtj;
      a.diagonal() *= 1.0 + lambda;
      const Eigen::Matrix<double, 6, 1> delta = -a.ldlt().solve(jtr);
      Rigid3d candidate = Rigid3d(QuaternionExp(delta.head<3>()), delta.tail<3>()) * *pose;
      candidate.rotation.normalize();
      const double next = cost(candidate);
      if (next < current) {
        const bool converged = current - next < 1e-12 * current;
        *pose = candidate;
        current = next;
        lambda = std::max(1e-8, lambda * 0.1);
        improved = true;
        if (converged) return true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return true;
}

AbsolutePoseRansacResult EstimateAbsolutePose(const AbsolutePoseRansacOptions& options,
                                              const std::vector<Eigen::Vector2d>& normalized,
                                              const std::vector<Eigen::Vector3d>& points) {
  AbsolutePoseRansacResult result;
  const int n = static_cast<int>(points.size());
  if (n < 4 || static_cast<int>(normalized.size()) != n) return result;
  std::vector<Eigen::Vector3d> bearings(n);
  for (int k = 0; k < n; ++k) bearings[k] = normalized[k].homogeneous().normalized();
  auto count_inliers = [&](const Rigid3d& pose, std::vector<char>* mask) {
    const Eigen::Matrix3d rotation = pose.rotation.toRotationMatrix();
    int count = 0;
    for (int k = 0; k < n; ++k) {
      const bool inlier = ReprojectionError(rotation, pose.translation, normalized[k], points[k]) < options.max_error;
      if (mask) (*mask)[k] = inlier;
      count += inlier ? 1 : 0;
    }
    return count;
  };
  std::mt19937 rng(options.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  int best_count = 0;
  Rigid3d best;
  int max_trials = options.max_num_trials;
  int trial = 0;
  for (; trial < max_trials; ++trial) {
    int s[3];
    s[0] = pick(rng);
    do s[1] = pick(rng); while (s[1] == s[0]);
    do s[2] = pick(rng); while (s[2] == s[0] || s[2] == s[1]);
    for (const Rigid3d& pose : SolveP3P({bearings[s[0]], bearings[s[1]], bearings[s[2]]},
                                        {points[s[0]], points[s[1]], points[s[2]]})) {
      const int count = count_inliers(pose, nullptr);
      if (count <= best_count) continue;
      best_count = count;
      best = pose;
      // Trials for `confidence` of one all-inlier sample at this inlier ratio.
      const double ratio = static_cast<double>(count) / n;
      const double p_fail = 1.0 - ratio * ratio * ratio;
      double needed = p_fail <= 0 ? 0.0 : std::log(1.0 - options.confidence) / std::log(p_fail);
      // Bounded in double: at a tiny inlier ratio the count overflows an int (or is -inf).
      if (!std::isfinite(needed) || needed > options.max_num_trials) needed = options.max_num_trials;
      max_trials = std::max(std::min(options.min_num_trials, options.max_num_trials),
                            static_cast<int>(std::ceil(std::max(needed, 0.0))));
    }
  }
  result.num_trials = trial;
  if (best_count < 4) return result;
  result.inliers.assign(n, 0);
  count_inliers(best, &result.inliers);
  for (int round = 0; round < options.num_refinement_rounds; ++round) {
    Rigid3d refined = best;
    if (!RefineAbsolutePose(normalized, points, result.inliers, 20, options.refinement_loss_scale, &refined)) break;
    std::vector<char> mask(n, 0);
    const int count = count_inliers(refined, &mask);
    // The refined pose may lose an outlier that the sample's pose let in; a
    // collapse means the refinement went astray.
    if (count < 4 || count < best_count / 2) break;
    const bool same = mask == result.inliers;
    best = refined;
    best_count = count;
    result.inliers = std::move(mask);
    if (same) break;
  }
  result.pose = best;
  result.num_inliers = best_count;
  result.success = true;
  return result;
}

}  // namespace salientgs
