// Full-image forward (projection, 16x16 tile binning, front-to-back
// compositing; gaussian_splatting.md §2-§4) and backward (§5) of the CPU
// reference. OpenMP over Gaussians and tiles; the backward reduces per-thread
// buffers in a fixed order so results are deterministic for a thread count.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <omp.h>

#include "gs_trainer/render/cpu/projection.h"

namespace salientgs {
namespace cpu {

template <typename T>
struct RenderState {
  int width = 0, height = 0, grid_x = 0, grid_y = 0;
  int sh_degree = 0;
  std::array<T, 3> background = {T(0), T(0), T(0)};
  RasterSettings settings;
  std::vector<ProjectedGaussian<T>> projected;  // [N]
  std::vector<std::vector<int32_t>> tile_lists;  // [grid_y*grid_x], front to back
  std::vector<T> final_T;                        // [H*W]
  std::vector<int32_t> n_contrib;                // [H*W]: last composited list entry + 1
  std::vector<T> rgb;                            // [H*W*3]
  std::vector<T> alpha;                          // [H*W]
  int num_visible = 0;
};

// The per-pixel data of one Gaussian, packed per tile for cache locality.
template <typename T>
struct Splat {
  T u, v, a, b, c, opacity, sigma_cut, color[3];
};

template <typename T>
void PackTile(const std::vector<ProjectedGaussian<T>>& projected, const std::vector<int32_t>& list,
              std::vector<Splat<T>>* splats) {
  splats->resize(list.size());
  for (size_t j = 0; j < list.size(); ++j) {
    const ProjectedGaussian<T>& g = projected[list[j]];
    (*splats)[j] = Splat<T>{g.u, g.v, g.conic[0], g.conic[1], g.conic[2], g.opacity, g.sigma_cut,
                            {g.color[0], g.color[1], g.color[2]}};
  }
}

// Tile rectangle [x0, x1) x [y0, y1) of a projected Gaussian.
template <typename T>
void TileRect(const ProjectedGaussian<T>& g, int grid_x, int grid_y, int* x0, int* x1, int* y0,
              int* y1) {
  auto clampi = [](double v, int hi) { return static_cast<int>(std::min<double>(hi, std::max(0.0, v))); };
  const double u = static_cast<double>(g.u), v = static_cast<double>(g.v);
  *x0 = clampi(std::floor((u - g.radius_x) / kTileSize), grid_x);
  *x1 = clampi(std::floor((u + g.radius_x + kTileSize - 1) / kTileSize), grid_x);
  *y0 = clampi(std::floor((v - g.radius_y) / kTileSize), grid_y);
  *y1 = clampi(std::floor((v + g.radius_y + kTileSize - 1) / kTileSize), grid_y);
}

// Calls fn(row, col) for each pixel of a tile, row by row.
template <typename Fn>
void ForEachTilePixel(int tile, int grid_x, int width, int height, Fn&& fn) {
  const int tx = tile % grid_x, ty = tile / grid_x;
  for (int row = ty * kTileSize; row < std::min(height, (ty + 1) * kTileSize); ++row) {
    for (int col = tx * kTileSize; col < std::min(width, (tx + 1) * kTileSize); ++col) fn(row, col);
  }
}

// One splat at one pixel centre: the offset from the pixel to the splat's centre, the
// Gaussian's value there and the alpha it composites (clamped unless smooth).
template <typename T>
struct SplatSample {
  T dx, dy, gaussian, raw_alpha, alpha;
};

// False when the splat adds nothing to the pixel: behind the conic's support, or (not
// smooth) under the alpha threshold.
template <typename T>
bool SampleSplat(const Splat<T>& g, T px, T py, bool smooth, SplatSample<T>* s) {
  s->dx = g.u - px;
  s->dy = g.v - py;
  const T sigma = T(0.5) * (g.a * s->dx * s->dx + g.c * s->dy * s->dy) + g.b * s->dx * s->dy;
  // Beyond sigma_cut alpha < 1/255 for sure: skipped below anyway, without the exp.
  if (sigma < T(0) || sigma > g.sigma_cut) return false;
  s->gaussian = std::exp(-sigma);
  s->raw_alpha = g.opacity * s->gaussian;
  s->alpha = s->raw_alpha;
  if (!smooth) {
    s->alpha = std::min(T(kAlphaMax), s->raw_alpha);
    if (s->alpha < T(kAlphaMin)) return false;
  }
  return true;
}

// The front-to-back compositing of one pixel (pixel centre px, py) over its tile's
// depth-sorted splats (§4): composite(j, alpha, Tr) receives each splat the pixel
// composites, with Tr the transmittance in front of it; returns the transmittance left.
// The forward pass and the importance accumulation (importance.h) both walk it.
template <typename T, typename Composite>
T CompositePixel(const std::vector<Splat<T>>& splats, T px, T py, bool smooth, Composite&& composite) {
  T Tr = T(1);
  SplatSample<T> s;
  for (size_t j = 0; j < splats.size(); ++j) {
    if (!SampleSplat(splats[j], px, py, smooth, &s)) continue;
    const T T_next = Tr * (T(1) - s.alpha);
    if (!smooth && T_next < T(kTransmittanceMin)) break;
    composite(j, s.alpha, Tr);
    Tr = T_next;
  }
  return Tr;
}

template <typename T>
void RenderForward(const ParamArrays<T>& p, const CameraT<T>& cam, int sh_degree,
                   const std::array<T, 3>& background, const RasterSettings& settings,
                   RenderState<T>* st) {
  const int64_t n = p.Size();
  const int W = cam.width, H = cam.height;
  st->width = W;
  st->height = H;
  st->grid_x = (W + kTileSize - 1) / kTileSize;
  st->grid_y = (H + kTileSize - 1) / kTileSize;
  st->sh_degree = sh_degree;
  st->background = background;
  st->settings = settings;
  st->projected.assign(n, ProjectedGaussian<T>());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) st->projected[i] = ProjectGaussian(p, i, cam, sh_degree, settings);

  // Binning in Gaussian order, then a stable sort by depth (ties keep index order).
  const int num_tiles = st->grid_x * st->grid_y;
  st->tile_lists.assign(num_tiles, {});
  st->num_visible = 0;
  for (int64_t i = 0; i < n; ++i) {
    const ProjectedGaussian<T>& g = st->projected[i];
    if (!g.valid) continue;
    ++st->num_visible;
    int x0, x1, y0, y1;
    TileRect(g, st->grid_x, st->grid_y, &x0, &x1, &y0, &y1);
    for (int ty = y0; ty < y1; ++ty) {
      for (int tx = x0; tx < x1; ++tx) st->tile_lists[ty * st->grid_x + tx].push_back(static_cast<int32_t>(i));
    }
  }
  st->final_T.assign(static_cast<size_t>(W) * H, T(1));
  st->n_contrib.assign(static_cast<size_t>(W) * H, 0);
  st->rgb.assign(static_cast<size_t>(W) * H * 3, T(0));
  st->alpha.assign(static_cast<size_t>(W) * H, T(0));

#pragma omp parallel
  {
  std::vector<Splat<T>> splats;
#pragma omp for schedule(static)
  for (int tile = 0; tile < num_tiles; ++tile) {
    std::vector<int32_t>& list = st->tile_lists[tile];
    std::stable_sort(list.begin(), list.end(), [&](int32_t a, int32_t b) {
      return st->projected[a].depth < st->projected[b].depth;
    });
    PackTile(st->projected, list, &splats);
    ForEachTilePixel(tile, st->grid_x, W, H, [&](int row, int col) {
      T C[3] = {T(0), T(0), T(0)};
      int32_t contrib = 0;
      const T Tr = CompositePixel(splats, T(col) + T(0.5), T(row) + T(0.5), settings.smooth,
                                  [&](size_t j, T alpha, T T_front) {
                                    for (int ch = 0; ch < 3; ++ch) C[ch] += splats[j].color[ch] * alpha * T_front;
                                    contrib = static_cast<int32_t>(j + 1);
                                  });
      const size_t pix = static_cast<size_t>(row) * W + col;
      st->final_T[pix] = Tr;
      st->n_contrib[pix] = contrib;
      st->alpha[pix] = T(1) - Tr;
      for (int ch = 0; ch < 3; ++ch) st->rgb[pix * 3 + ch] = C[ch] + Tr * background[ch];
    });
  }
  }  // omp parallel
}

// Back-propagates v_rgb [H*W*3] and v_alpha [H*W] (may be null) through the
// forward `st`. Overwrites `grads` (resized to p) and the camera gradient.
template <typename T>
void RenderBackward(const ParamArrays<T>& p, const CameraT<T>& cam, const RenderState<T>& st,
                    const T* v_rgb, const T* v_alpha, ParamArrays<T>* grads,
                    CameraGrad<T>* v_camera) {
  const int64_t n = p.Size();
  const int W = st.width, H = st.height;
  grads->sh_degree = p.sh_degree;
  grads->Resize(n);
  grads->SetZero();
  const int num_threads = omp_get_max_threads();
  std::vector<std::vector<ProjectedGrad<T>>> thread_grads(num_threads);
  const int num_tiles = st.grid_x * st.grid_y;
  const bool smooth = st.settings.smooth;

#pragma omp parallel num_threads(num_threads)
  {
    std::vector<ProjectedGrad<T>>& acc = thread_grads[omp_get_thread_num()];
    acc.assign(n, ProjectedGrad<T>());
    std::vector<Splat<T>> splats;
#pragma omp for schedule(static)
    for (int tile = 0; tile < num_tiles; ++tile) {
      const std::vector<int32_t>& list = st.tile_lists[tile];
      PackTile(st.projected, list, &splats);
      ForEachTilePixel(tile, st.grid_x, W, H, [&](int row, int col) {
          const size_t pix = static_cast<size_t>(row) * W + col;
          const T px = T(col) + T(0.5), py = T(row) + T(0.5);
          const T T_final = st.final_T[pix];
          const T vA = v_alpha ? v_alpha[pix] : T(0);
          const T vC[3] = {v_rgb[pix * 3], v_rgb[pix * 3 + 1], v_rgb[pix * 3 + 2]};
          const T bg_dot = st.background[0] * vC[0] + st.background[1] * vC[1] + st.background[2] * vC[2];
          T Tr = T_final;
          T buf[3] = {T(0), T(0), T(0)};
          for (int32_t j = st.n_contrib[pix] - 1; j >= 0; --j) {
            const int32_t gi = list[j];
            const Splat<T>& g = splats[j];
            SplatSample<T> s;
            if (!SampleSplat(g, px, py, smooth, &s)) continue;
            const T dx = s.dx, dy = s.dy, G = s.gaussian, raw_alpha = s.raw_alpha, alpha = s.alpha;
            const T one_minus = T(1) - alpha;
            Tr = Tr / one_minus;
            ProjectedGrad<T>& a = acc[gi];
            T v_alpha_g = T(0);
            for (int ch = 0; ch < 3; ++ch) {
              a.color[ch] += alpha * Tr * vC[ch];
              v_alpha_g += (g.color[ch] * Tr - buf[ch] / one_minus) * vC[ch];
              buf[ch] += g.color[ch] * alpha * Tr;
            }
            v_alpha_g += T_final / one_minus * vA - T_final / one_minus * bg_dot;
            if (smooth || raw_alpha <= T(kAlphaMax)) {
              const T v_sigma = -raw_alpha * v_alpha_g;
              a.conic[0] += T(0.5) * v_sigma * dx * dx;
              a.conic[1] += v_sigma * dx * dy;
              a.conic[2] += T(0.5) * v_sigma * dy * dy;
              a.u += v_sigma * (g.a * dx + g.b * dy);
              a.v += v_sigma * (g.b * dx + g.c * dy);
              a.opacity += G * v_alpha_g;
            }
          }
      });
    }
  }

  // Reduce the per-thread buffers in thread order, then the per-Gaussian backward.
  std::vector<Mat3<T>> thread_vR(num_threads, Mat3<T>::Zero());
  std::vector<Vec3<T>> thread_vt(num_threads, Vec3<T>::Zero());
  std::vector<Eigen::Matrix<T, 4, 1>> thread_vK(num_threads, Eigen::Matrix<T, 4, 1>::Zero());
#pragma omp parallel num_threads(num_threads)
  {
    const int tid = omp_get_thread_num();
#pragma omp for schedule(static)
    for (int64_t i = 0; i < n; ++i) {
      if (!st.projected[i].valid) continue;
      ProjectedGrad<T> g;
      for (int t = 0; t < num_threads; ++t) {
        const ProjectedGrad<T>& a = thread_grads[t][i];
        g.u += a.u;
        g.v += a.v;
        g.opacity += a.opacity;
        for (int k = 0; k < 3; ++k) {
          g.conic[k] += a.conic[k];
          g.color[k] += a.color[k];
        }
      }
      ProjectGaussianBackward(p, i, cam, st.sh_degree, st.settings, st.projected[i], g, grads,
                              &thread_vR[tid], &thread_vt[tid], &thread_vK[tid]);
    }
  }
  Mat3<T> vR = Mat3<T>::Zero();
  Vec3<T> vt = Vec3<T>::Zero();
  Eigen::Matrix<T, 4, 1> vK = Eigen::Matrix<T, 4, 1>::Zero();
  for (int t = 0; t < num_threads; ++t) {
    vR += thread_vR[t];
    vt += thread_vt[t];
    vK += thread_vK[t];
  }
  v_camera->SetZero();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) v_camera->viewmat[r * 4 + c] = vR(r, c);
    v_camera->viewmat[r * 4 + 3] = vt(r);
  }
  for (int k = 0; k < 4; ++k) v_camera->intrinsics[k] = vK(k);
}

}  // namespace cpu
}  // namespace salientgs
