// CPU reference of the importance-score accumulation
// (gs_trainer/strategy/importance_scores.h): after RenderForward of a view,
// walk every pixel's front-to-back list through the forward pass's compositing
// loop (CompositePixel, rasterize.h) and add, for each Gaussian the pixel composites, w times the pixel's
// phi_hi / phi_lo, and w itself; w = 1 (a hit) or its blend weight T * alpha.
// The GPU twin (cuda/raster/rasterize_importance.cu) walks the same lists.
// Per-thread buffers reduced in thread order: deterministic for a thread count.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <omp.h>

#include "gs_trainer/render/cpu/rasterize.h"

namespace salientgs {
namespace cpu {

// Per-Gaussian sums of one view (double, whatever T): index-aligned with st.projected.
struct AccumulationSums {
  std::vector<double> w_phi_hi, w_phi_lo, w, footprint;
};

template <typename T>
void AccumulateImportance(const RenderState<T>& st, const float* phi_hi, const float* phi_lo,
                          bool blend_weight, AccumulationSums* out) {
  const size_t n = st.projected.size();
  const int W = st.width, H = st.height;
  const int num_tiles = st.grid_x * st.grid_y;
  const int num_threads = omp_get_max_threads();
  // [thread][3*i + {hi, lo, w}]
  std::vector<std::vector<double>> acc(num_threads);
#pragma omp parallel num_threads(num_threads)
  {
    std::vector<double>& a = acc[omp_get_thread_num()];
    a.assign(3 * n, 0.0);
    std::vector<Splat<T>> splats;
#pragma omp for schedule(static)
    for (int tile = 0; tile < num_tiles; ++tile) {
      const std::vector<int32_t>& list = st.tile_lists[tile];  // depth-sorted by RenderForward
      PackTile(st.projected, list, &splats);
      ForEachTilePixel(tile, st.grid_x, W, H, [&](int row, int col) {
        const size_t pix = static_cast<size_t>(row) * W + col;
        const double hi = phi_hi[pix], lo = phi_lo[pix];
        CompositePixel(splats, T(col) + T(0.5), T(row) + T(0.5), st.settings.smooth, [&](size_t j, T alpha, T Tr) {
          const double w = blend_weight ? static_cast<double>(alpha * Tr) : 1.0;
          const size_t i = static_cast<size_t>(list[j]);
          a[3 * i] += w * hi;
          a[3 * i + 1] += w * lo;
          a[3 * i + 2] += w;
        });
      });
    }
  }
  out->w_phi_hi.assign(n, 0.0);
  out->w_phi_lo.assign(n, 0.0);
  out->w.assign(n, 0.0);
  out->footprint.assign(n, 0.0);
  for (int t = 0; t < num_threads; ++t) {
    const std::vector<double>& a = acc[t];
    if (a.empty()) continue;
    for (size_t i = 0; i < n; ++i) {
      out->w_phi_hi[i] += a[3 * i];
      out->w_phi_lo[i] += a[3 * i + 1];
      out->w[i] += a[3 * i + 2];
    }
  }
  // Footprint: the product of the screen box's half-sides (gsplat's radii), as the reference.
  for (size_t i = 0; i < n; ++i) {
    const ProjectedGaussian<T>& g = st.projected[i];
    if (g.valid) out->footprint[i] = static_cast<double>(g.radius_x) * static_cast<double>(g.radius_y);
  }
}

}  // namespace cpu
}  // namespace salientgs
