// Scalar-templated data of the CPU reference renderer: parameters, camera,
// per-Gaussian projection results, and the constants both backends share.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "cuda/include/gs_cuda/raster_config.h"
#include "gs_trainer/render/backend.h"

namespace salientgs {
namespace cpu {

// The thresholds, as the CUDA backend uses them (defined once in cuda/include/gs_cuda/raster_config.h).
using raster::kAlphaMax;
using raster::kAlphaMin;
using raster::kEps2d;
using raster::kFovClampMargin;
using raster::kMaxExtentSigma;
using raster::kTileSize;
using raster::kTransmittanceMin;

// "smooth" turns every non-differentiable switch off (alpha skip/clamp, early
// stop, radius/tile truncation, colour clamp) for finite-difference tests.
struct RasterSettings {
  bool smooth = false;
};

template <typename T>
struct ParamArrays {
  int sh_degree = 3;
  std::vector<T> means, log_scales, quats, opacity_logits, sh;

  int64_t Size() const { return static_cast<int64_t>(opacity_logits.size()); }
  int K() const { return NumShCoeffs(sh_degree); }
  void Resize(int64_t n) {
    means.resize(n * 3, T(0));
    log_scales.resize(n * 3, T(0));
    quats.resize(n * 4, T(0));
    opacity_logits.resize(n, T(0));
    sh.resize(n * K() * 3, T(0));
  }
  void SetZero() {
    for (auto* v : {&means, &log_scales, &quats, &opacity_logits, &sh}) v->assign(v->size(), T(0));
  }
  template <typename U>
  static ParamArrays From(const U& p) {  // U: GaussianParams or ParamArrays<other>
    ParamArrays out;
    out.sh_degree = p.sh_degree;
    out.means.assign(p.means.begin(), p.means.end());
    out.log_scales.assign(p.log_scales.begin(), p.log_scales.end());
    out.quats.assign(p.quats.begin(), p.quats.end());
    out.opacity_logits.assign(p.opacity_logits.begin(), p.opacity_logits.end());
    out.sh.assign(p.sh.begin(), p.sh.end());
    return out;
  }
  // First n Gaussians as GaussianParams (float).
  GaussianParams ToFloat(int64_t n) const {
    GaussianParams out;
    out.sh_degree = sh_degree;
    const int64_t k = K();
    out.means.assign(means.begin(), means.begin() + n * 3);
    out.log_scales.assign(log_scales.begin(), log_scales.begin() + n * 3);
    out.quats.assign(quats.begin(), quats.begin() + n * 4);
    out.opacity_logits.assign(opacity_logits.begin(), opacity_logits.begin() + n);
    out.sh.assign(sh.begin(), sh.begin() + n * k * 3);
    return out;
  }
};

template <typename T>
struct CameraT {
  Eigen::Matrix<T, 3, 3> R = Eigen::Matrix<T, 3, 3>::Identity();
  Eigen::Matrix<T, 3, 1> t = Eigen::Matrix<T, 3, 1>::Zero();
  T fx = T(1), fy = T(1), cx = T(0), cy = T(0);
  int width = 0, height = 0;
  T near_plane = T(0.01), far_plane = T(1e10);

  static CameraT From(const RenderCamera& c) {
    CameraT out;
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) out.R(r, col) = T(c.cam_from_world[r * 4 + col]);
      out.t(r) = T(c.cam_from_world[r * 4 + 3]);
    }
    out.fx = T(c.fx); out.fy = T(c.fy); out.cx = T(c.cx); out.cy = T(c.cy);
    out.width = c.width; out.height = c.height;
    out.near_plane = T(c.near_plane); out.far_plane = T(c.far_plane);
    return out;
  }
  Eigen::Matrix<T, 3, 1> Center() const { return -R.transpose() * t; }
};

// One Gaussian as seen by one camera (the forward state the backward reuses).
template <typename T>
struct ProjectedGaussian {
  bool valid = false;
  T u = 0, v = 0, depth = 0;  // mean2d in pixels, camera z
  T conic[3] = {0, 0, 0};     // (a, b, c) of the inverse 2D covariance
  T opacity = 0;              // sigmoid(logit)
  // Pixels with sigma above this have alpha < 1/255 for sure (ln(255 o) + 1e-3;
  // +inf in smooth mode): the rasteriser skips them without evaluating exp.
  T sigma_cut = 0;
  T color[3] = {0, 0, 0};     // after the +0.5 offset and the clamp
  bool color_clamped[3] = {false, false, false};
  int radius_x = 0, radius_y = 0;
};

// dL/d(camera) of a backward pass: the row-major 4x4 view matrix [R t; 0 1]
// (row 3 zero) and the intrinsics (fx, fy, cx, cy).
template <typename T>
struct CameraGrad {
  std::array<T, 16> viewmat{};
  std::array<T, 4> intrinsics{};
  void SetZero() {
    viewmat.fill(T(0));
    intrinsics.fill(T(0));
  }
};

// Gradients w.r.t. one Gaussian's projected quantities (accumulated by the rasteriser).
template <typename T>
struct ProjectedGrad {
  T u = 0, v = 0;
  T conic[3] = {0, 0, 0};
  T opacity = 0;
  T color[3] = {0, 0, 0};
};

}  // namespace cpu
}  // namespace salientgs
