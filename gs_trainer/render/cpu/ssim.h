// SSIM with an 11x11 Gaussian window (sigma 1.5), C1 = 0.01^2, C2 = 0.03^2,
// over "valid" windows only (gaussian_splatting.md §7), with its analytic
// gradient w.r.t. the first image. Images are [H*W*3] row-major.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace cpu {

constexpr int kSsimWindow = 11;

template <typename T>
std::array<T, kSsimWindow> SsimWeights() {
  std::array<double, kSsimWindow> w;
  double sum = 0;
  for (int i = 0; i < kSsimWindow; ++i) {
    const double d = i - kSsimWindow / 2;
    w[i] = std::exp(-d * d / (2 * 1.5 * 1.5));
    sum += w[i];
  }
  std::array<T, kSsimWindow> out;
  for (int i = 0; i < kSsimWindow; ++i) out[i] = T(w[i] / sum);
  return out;
}

namespace internal {
// Valid separable convolution of one plane [H*W] -> [(H-10)*(W-10)].
template <typename T>
void ConvValid(const std::vector<T>& in, int W, int H, const std::array<T, kSsimWindow>& w,
               std::vector<T>* out) {
  const int Wv = W - kSsimWindow + 1, Hv = H - kSsimWindow + 1;
  std::vector<T> tmp(static_cast<size_t>(H) * Wv);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < Wv; ++c) {
      T s = T(0);
      for (int k = 0; k < kSsimWindow; ++k) s += w[k] * in[r * W + c + k];
      tmp[r * Wv + c] = s;
    }
  out->assign(static_cast<size_t>(Hv) * Wv, T(0));
  for (int r = 0; r < Hv; ++r)
    for (int c = 0; c < Wv; ++c) {
      T s = T(0);
      for (int k = 0; k < kSsimWindow; ++k) s += w[k] * tmp[(r + k) * Wv + c];
      (*out)[r * Wv + c] = s;
    }
}
// The transpose of ConvValid: [(H-10)*(W-10)] -> [H*W].
template <typename T>
void ConvValidTranspose(const std::vector<T>& in, int W, int H, const std::array<T, kSsimWindow>& w,
                        std::vector<T>* out) {
  const int Wv = W - kSsimWindow + 1, Hv = H - kSsimWindow + 1;
  std::vector<T> tmp(static_cast<size_t>(H) * Wv, T(0));
  for (int r = 0; r < Hv; ++r)
    for (int c = 0; c < Wv; ++c)
      for (int k = 0; k < kSsimWindow; ++k) tmp[(r + k) * Wv + c] += w[k] * in[r * Wv + c];
  out->assign(static_cast<size_t>(H) * W, T(0));
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < Wv; ++c)
      for (int k = 0; k < kSsimWindow; ++k) (*out)[r * W + c + k] += w[k] * tmp[r * Wv + c];
}
}  // namespace internal

// Mean SSIM of x against y; when grad_x is not null it receives dSSIM/dx [H*W*3].
template <typename T>
T Ssim(const T* x, const T* y, int W, int H, std::vector<T>* grad_x) {
  THROW_CHECK_MSG(W >= kSsimWindow && H >= kSsimWindow,
                  "SSIM needs images of at least 11x11 pixels, got " << W << "x" << H);
  const std::array<T, kSsimWindow> w = SsimWeights<T>();
  const int Wv = W - kSsimWindow + 1, Hv = H - kSsimWindow + 1;
  const size_t np = static_cast<size_t>(W) * H, nv = static_cast<size_t>(Wv) * Hv;
  const T C1 = T(0.01 * 0.01), C2 = T(0.03 * 0.03);
  const T count = T(3.0 * nv);
  if (grad_x) grad_x->assign(np * 3, T(0));
  T total = T(0);
  std::vector<T> px(np), py(np), pxx(np), pyy(np), pxy(np);
  std::vector<T> mx, my, mxx, myy, mxy;
  for (int ch = 0; ch < 3; ++ch) {
    for (size_t i = 0; i < np; ++i) {
      px[i] = x[i * 3 + ch];
      py[i] = y[i * 3 + ch];
      pxx[i] = px[i] * px[i];
      pyy[i] = py[i] * py[i];
      pxy[i] = px[i] * py[i];
    }
    internal::ConvValid(px, W, H, w, &mx);
    internal::ConvValid(py, W, H, w, &my);
    internal::ConvValid(pxx, W, H, w, &mxx);
    internal::ConvValid(pyy, W, H, w, &myy);
    internal::ConvValid(pxy, W, H, w, &mxy);
    std::vector<T> g_mu, g_2, g_xy;
    if (grad_x) {
      g_mu.resize(nv);
      g_2.resize(nv);
      g_xy.resize(nv);
    }
    for (size_t q = 0; q < nv; ++q) {
      const T mux = mx[q], muy = my[q];
      const T sxx = mxx[q] - mux * mux, syy = myy[q] - muy * muy, sxy = mxy[q] - mux * muy;
      const T A1 = T(2) * mux * muy + C1, A2 = T(2) * sxy + C2;
      const T B1 = mux * mux + muy * muy + C1, B2 = sxx + syy + C2;
      total += (A1 * A2) / (B1 * B2);
      if (grad_x) {
        const T m = T(1) / count;
        const T dS_dmu = T(2) * muy * A2 / (B1 * B2) - T(2) * mux * A1 * A2 / (B1 * B1 * B2);
        const T dS_dsxx = -A1 * A2 / (B1 * B2 * B2);
        const T dS_dsxy = T(2) * A1 / (B1 * B2);
        g_mu[q] = m * (dS_dmu - T(2) * mux * dS_dsxx - muy * dS_dsxy);
        g_2[q] = m * dS_dsxx;
        g_xy[q] = m * dS_dsxy;
      }
    }
    if (grad_x) {
      std::vector<T> c_mu, c_2, c_xy;
      internal::ConvValidTranspose(g_mu, W, H, w, &c_mu);
      internal::ConvValidTranspose(g_2, W, H, w, &c_2);
      internal::ConvValidTranspose(g_xy, W, H, w, &c_xy);
      for (size_t i = 0; i < np; ++i)
        (*grad_x)[i * 3 + ch] = c_mu[i] + T(2) * px[i] * c_2[i] + py[i] * c_xy[i];
    }
  }
  return total / count;
}

// L = (1 - lambda) L1 + lambda (1 - SSIM) of render against target, and
// dL/drender into v_render [H*W*3] when not null.
template <typename T>
struct PhotometricLossResult {
  T loss = 0, l1 = 0, ssim = 0;
};

template <typename T>
PhotometricLossResult<T> PhotometricLoss(const T* render, const T* target, int W, int H, T lambda,
                                         std::vector<T>* v_render) {
  PhotometricLossResult<T> r;
  const size_t n = static_cast<size_t>(W) * H * 3;
  std::vector<T> v_ssim;
  r.ssim = Ssim(render, target, W, H, v_render ? &v_ssim : nullptr);
  T l1 = T(0);
  for (size_t i = 0; i < n; ++i) l1 += std::abs(render[i] - target[i]);
  r.l1 = l1 / T(n);
  r.loss = (T(1) - lambda) * r.l1 + lambda * (T(1) - r.ssim);
  if (v_render) {
    v_render->resize(n);
    const T w1 = (T(1) - lambda) / T(n);
    for (size_t i = 0; i < n; ++i) {
      const T d = render[i] - target[i];
      const T sgn = d > T(0) ? T(1) : (d < T(0) ? T(-1) : T(0));
      (*v_render)[i] = w1 * sgn - lambda * v_ssim[i];
    }
  }
  return r;
}

}  // namespace cpu
}  // namespace salientgs
