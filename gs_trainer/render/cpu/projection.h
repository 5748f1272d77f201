// Per-Gaussian projection (EWA splatting, gaussian_splatting.md §2, §6) and its
// analytic backward (§5.2-§5.4), including the view-matrix and intrinsics gradients.
// Templated on the scalar type: the CPU backend runs it in float or double,
// the finite-difference tests in double.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "gs_trainer/render/cpu/sh.h"
#include "gs_trainer/render/cpu/types.h"

namespace salientgs {
namespace cpu {

template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

// Rotation of the normalised quaternion (w, x, y, z).
template <typename T>
Mat3<T> QuatToRotation(T w, T x, T y, T z) {
  Mat3<T> R;
  R << T(1) - T(2) * (y * y + z * z), T(2) * (x * y - w * z), T(2) * (x * z + w * y),
      T(2) * (x * y + w * z), T(1) - T(2) * (x * x + z * z), T(2) * (y * z - w * x),
      T(2) * (x * z - w * y), T(2) * (y * z + w * x), T(1) - T(2) * (x * x + y * y);
  return R;
}

// dL/d(w,x,y,z) of the normalised quaternion from G = dL/dR.
template <typename T>
Eigen::Matrix<T, 4, 1> QuatToRotationVjp(T w, T x, T y, T z, const Mat3<T>& G) {
  Eigen::Matrix<T, 4, 1> g;
  g(0) = T(2) * (-z * G(0, 1) + y * G(0, 2) + z * G(1, 0) - x * G(1, 2) - y * G(2, 0) + x * G(2, 1));
  g(1) = T(2) * (y * G(0, 1) + z * G(0, 2) + y * G(1, 0) - T(2) * x * G(1, 1) - w * G(1, 2) +
                 z * G(2, 0) + w * G(2, 1) - T(2) * x * G(2, 2));
  g(2) = T(2) * (-T(2) * y * G(0, 0) + x * G(0, 1) + w * G(0, 2) + x * G(1, 0) + z * G(1, 2) -
                 w * G(2, 0) + z * G(2, 1) - T(2) * y * G(2, 2));
  g(3) = T(2) * (-T(2) * z * G(0, 0) - w * G(0, 1) + x * G(0, 2) + w * G(1, 0) - T(2) * z * G(1, 1) +
                 y * G(1, 2) + x * G(2, 0) + y * G(2, 1));
  return g;
}

template <typename T>
T Sigmoid(T x) {
  return T(1) / (T(1) + std::exp(-x));
}

// Intermediate values shared by the forward and the backward of one Gaussian.
template <typename T>
struct ProjectionCache {
  Eigen::Matrix<T, 4, 1> qn;  // normalised quaternion
  T qnorm = 1;
  Mat3<T> Rq, M, Sigma;  // rotation, R diag(s), world covariance
  Vec3<T> s, tc, dir;    // scales, camera-space mean, view direction (unnormalised)
  Mat3<T> Sc;            // camera-space covariance
  Eigen::Matrix<T, 2, 3> J;
  bool clamp_x = false, clamp_y = false;
  T tx = 0, ty = 0;
  Eigen::Matrix<T, 2, 2> S2;  // dilated 2D covariance
};

// Forward of Gaussian i for `cam` at active SH degree `sh_degree`.
template <typename T>
ProjectedGaussian<T> ProjectGaussian(const ParamArrays<T>& p, int64_t i, const CameraT<T>& cam,
                                     int sh_degree, const RasterSettings& settings,
                                     ProjectionCache<T>* cache_out = nullptr) {
  ProjectedGaussian<T> out;
  ProjectionCache<T> local;
  ProjectionCache<T>& c = cache_out ? *cache_out : local;
  const T* q = &p.quats[i * 4];
  c.qnorm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(c.qnorm > T(0))) return out;
  c.qn << q[0] / c.qnorm, q[1] / c.qnorm, q[2] / c.qnorm, q[3] / c.qnorm;
  c.Rq = QuatToRotation(c.qn(0), c.qn(1), c.qn(2), c.qn(3));
  c.s << std::exp(p.log_scales[i * 3]), std::exp(p.log_scales[i * 3 + 1]),
      std::exp(p.log_scales[i * 3 + 2]);
  c.M = c.Rq * c.s.asDiagonal();
  c.Sigma = c.M * c.M.transpose();
  const Vec3<T> mu(p.means[i * 3], p.means[i * 3 + 1], p.means[i * 3 + 2]);
  c.tc = cam.R * mu + cam.t;
  const T x = c.tc(0), y = c.tc(1), z = c.tc(2);
  if (!(z >= cam.near_plane) || z > cam.far_plane) return out;
  c.Sc = cam.R * c.Sigma * cam.R.transpose();

  const T W = T(cam.width), H = T(cam.height);
  const T tan_fx = W / (T(2) * cam.fx), tan_fy = H / (T(2) * cam.fy);
  const T lim_x_pos = (W - cam.cx) / cam.fx + T(kFovClampMargin) * tan_fx;
  const T lim_x_neg = cam.cx / cam.fx + T(kFovClampMargin) * tan_fx;
  const T lim_y_pos = (H - cam.cy) / cam.fy + T(kFovClampMargin) * tan_fy;
  const T lim_y_neg = cam.cy / cam.fy + T(kFovClampMargin) * tan_fy;
  const T rx = x / z, ry = y / z;
  c.clamp_x = rx < -lim_x_neg || rx > lim_x_pos;
  c.clamp_y = ry < -lim_y_neg || ry > lim_y_pos;
  c.tx = z * std::min(lim_x_pos, std::max(-lim_x_neg, rx));
  c.ty = z * std::min(lim_y_pos, std::max(-lim_y_neg, ry));
  c.J << cam.fx / z, T(0), -cam.fx * c.tx / (z * z), T(0), cam.fy / z, -cam.fy * c.ty / (z * z);
  c.S2 = c.J * c.Sc * c.J.transpose();
  c.S2(0, 0) += T(kEps2d);
  c.S2(1, 1) += T(kEps2d);
  const T det = c.S2(0, 0) * c.S2(1, 1) - c.S2(0, 1) * c.S2(0, 1);
  if (!(det > T(0))) return out;
  out.conic[0] = c.S2(1, 1) / det;
  out.conic[1] = -c.S2(0, 1) / det;
  out.conic[2] = c.S2(0, 0) / det;
  out.u = cam.fx * x / z + cam.cx;
  out.v = cam.fy * y / z + cam.cy;
  out.depth = z;
  out.opacity = Sigmoid(p.opacity_logits[i]);

  out.sigma_cut = settings.smooth ? std::numeric_limits<T>::infinity()
                                  : std::log(T(255) * out.opacity) + T(1e-3);
  if (settings.smooth) {
    out.radius_x = out.radius_y = 1 << 20;  // every pixel
  } else {
    if (out.opacity < T(kAlphaMin)) return out;
    const T extent = std::min(T(kMaxExtentSigma), std::sqrt(T(2) * std::log(T(255) * out.opacity)));
    out.radius_x = static_cast<int>(std::ceil(extent * std::sqrt(c.S2(0, 0))));
    out.radius_y = static_cast<int>(std::ceil(extent * std::sqrt(c.S2(1, 1))));
    if (out.radius_x <= 0 || out.radius_y <= 0) return out;
    if (out.u + T(out.radius_x) <= T(0) || out.u - T(out.radius_x) >= W ||
        out.v + T(out.radius_y) <= T(0) || out.v - T(out.radius_y) >= H) {
      return out;
    }
  }

  // View-dependent colour.
  c.dir = mu - cam.Center();
  const T dn = c.dir.norm();
  const Vec3<T> d = dn > T(0) ? Vec3<T>(c.dir / dn) : Vec3<T>(T(0), T(0), T(1));
  const int num_coeffs = NumShCoeffs(sh_degree);
  T Y[16];
  EvalShBasis<T>(num_coeffs, d(0), d(1), d(2), Y, nullptr);
  const int K = p.K();
  for (int ch = 0; ch < 3; ++ch) {
    T col = T(0.5);
    for (int k = 0; k < num_coeffs; ++k) col += Y[k] * p.sh[(i * K + k) * 3 + ch];
    out.color_clamped[ch] = !settings.smooth && col < T(0);
    out.color[ch] = out.color_clamped[ch] ? T(0) : col;
  }
  out.valid = true;
  return out;
}

// Backward of Gaussian i: writes its parameter gradients into `grads` (row i,
// overwritten) and adds its share of the view-matrix gradient to (v_R, v_t)
// and of the intrinsics gradient to v_K = dL/d(fx, fy, cx, cy).
template <typename T>
void ProjectGaussianBackward(const ParamArrays<T>& p, int64_t i, const CameraT<T>& cam,
                             int sh_degree, const RasterSettings& settings,
                             const ProjectedGaussian<T>& proj, const ProjectedGrad<T>& g,
                             ParamArrays<T>* grads, Mat3<T>* v_R, Vec3<T>* v_t,
                             Eigen::Matrix<T, 4, 1>* v_K) {
  if (!proj.valid) return;
  ProjectionCache<T> c;
  ProjectGaussian(p, i, cam, sh_degree, settings, &c);
  const Vec3<T> mu(p.means[i * 3], p.means[i * 3 + 1], p.means[i * 3 + 2]);
  const T x = c.tc(0), y = c.tc(1), z = c.tc(2);

  // Colour -> SH coefficients and view direction.
  const int K = p.K();
  const int num_coeffs = NumShCoeffs(sh_degree);
  const T dn = c.dir.norm();
  const Vec3<T> d = dn > T(0) ? Vec3<T>(c.dir / dn) : Vec3<T>(T(0), T(0), T(1));
  T Y[16], dY[16][3];
  EvalShBasis<T>(num_coeffs, d(0), d(1), d(2), Y, dY);
  Vec3<T> v_dhat = Vec3<T>::Zero();
  for (int ch = 0; ch < 3; ++ch) {
    const T vc = proj.color_clamped[ch] ? T(0) : g.color[ch];
    for (int k = 0; k < num_coeffs; ++k) {
      const T coeff = p.sh[(i * K + k) * 3 + ch];
      grads->sh[(i * K + k) * 3 + ch] = Y[k] * vc;
      for (int a = 0; a < 3; ++a) v_dhat(a) += dY[k][a] * coeff * vc;
    }
  }
  Vec3<T> v_dir = Vec3<T>::Zero();
  if (dn > T(0)) v_dir = (Mat3<T>::Identity() - d * d.transpose()) * v_dhat / dn;

  // Conic -> 2D covariance.
  Eigen::Matrix<T, 2, 2> conic;
  conic << proj.conic[0], proj.conic[1], proj.conic[1], proj.conic[2];
  Eigen::Matrix<T, 2, 2> V;
  V << g.conic[0], g.conic[1] / T(2), g.conic[1] / T(2), g.conic[2];
  const Eigen::Matrix<T, 2, 2> v_S2 = -conic * V * conic;

  // Perspective projection.
  const Mat3<T> v_Sc = c.J.transpose() * v_S2 * c.J;
  const Eigen::Matrix<T, 2, 3> v_J = T(2) * v_S2 * c.J * c.Sc;
  Vec3<T> v_tc;
  v_tc(0) = cam.fx / z * g.u;
  v_tc(1) = cam.fy / z * g.v;
  v_tc(2) = -(cam.fx * x * g.u + cam.fy * y * g.v) / (z * z);
  const T z2 = z * z, z3 = z2 * z;
  v_tc(2) += -cam.fx / z2 * v_J(0, 0) - cam.fy / z2 * v_J(1, 1);
  if (c.clamp_x) {
    v_tc(2) += cam.fx * c.tx / z3 * v_J(0, 2);
  } else {
    v_tc(0) += -cam.fx / z2 * v_J(0, 2);
    v_tc(2) += T(2) * cam.fx * c.tx / z3 * v_J(0, 2);
  }
  if (c.clamp_y) {
    v_tc(2) += cam.fy * c.ty / z3 * v_J(1, 2);
  } else {
    v_tc(1) += -cam.fy / z2 * v_J(1, 2);
    v_tc(2) += T(2) * cam.fy * c.ty / z3 * v_J(1, 2);
  }

  // Intrinsics: u = fx x/z + cx, v = fy y/z + cy, and J's rows scale with fx, fy. Where the
  // FoV band clamps, fx tx = z (W - cx + m W/2) or -z (cx + m W/2): J(0, 2) no longer depends on
  // fx but moves with cx (d/dcx = 1/z at either limit); likewise in y.
  (*v_K)(0) += g.u * x / z + v_J(0, 0) * c.J(0, 0) / cam.fx;
  (*v_K)(1) += g.v * y / z + v_J(1, 1) * c.J(1, 1) / cam.fy;
  (*v_K)(2) += g.u;
  (*v_K)(3) += g.v;
  if (c.clamp_x) {
    (*v_K)(2) += v_J(0, 2) / z;
  } else {
    (*v_K)(0) += v_J(0, 2) * c.J(0, 2) / cam.fx;
  }
  if (c.clamp_y) {
    (*v_K)(3) += v_J(1, 2) / z;
  } else {
    (*v_K)(1) += v_J(1, 2) * c.J(1, 2) / cam.fy;
  }

  // World -> camera.
  const Vec3<T> v_mu = cam.R.transpose() * v_tc + v_dir;
  const Mat3<T> v_Sigma = cam.R.transpose() * v_Sc * cam.R;
  *v_R += v_tc * mu.transpose() + T(2) * v_Sc * cam.R * c.Sigma;
  *v_t += v_tc;
  // View direction d = mu + R^T t (camera centre -R^T t).
  *v_R += cam.t * v_dir.transpose();
  *v_t += cam.R * v_dir;

  // Covariance -> rotation and scales.
  const Mat3<T> v_M = T(2) * v_Sigma * c.M;
  const Mat3<T> v_Rq = v_M * c.s.asDiagonal();
  for (int a = 0; a < 3; ++a) {
    const T v_s = c.Rq.col(a).dot(v_M.col(a));
    grads->log_scales[i * 3 + a] = v_s * c.s(a);
    grads->means[i * 3 + a] = v_mu(a);
  }
  const Eigen::Matrix<T, 4, 1> v_qn = QuatToRotationVjp(c.qn(0), c.qn(1), c.qn(2), c.qn(3), v_Rq);
  const Eigen::Matrix<T, 4, 1> v_q = (v_qn - v_qn.dot(c.qn) * c.qn) / c.qnorm;
  for (int a = 0; a < 4; ++a) grads->quats[i * 4 + a] = v_q(a);
  grads->opacity_logits[i] = g.opacity * proj.opacity * (T(1) - proj.opacity);
}

}  // namespace cpu
}  // namespace salientgs
