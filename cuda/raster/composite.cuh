// SPDX-License-Identifier: BSD-3-Clause
// The front-to-back compositing walk over one 16x16 tile, one thread per pixel, shared by the
// forward pass (rasterize_fwd.cu) and the importance accumulation (rasterize_importance.cu), so
// that both composite exactly the same Gaussians. The CPU twin is CompositePixel
// (gs_trainer/render/cpu/rasterize.h).
#pragma once

#include "cuda/include/gs_cuda/raster_config.h"

namespace salientgs {
namespace cuda {

// The conic's quadratic form at the offset (dx, dy) from the Gaussian's centre: alpha is
// opacity * exp(-sigma). co = (conic a, b, c, opacity).
__device__ __forceinline__ float ConicSigma(float4 co, float dx, float dy) {
  return 0.5f * (co.x * dx * dx + co.z * dy * dy) + co.y * dx * dy;
}

// Walks the tile's depth-sorted list gaussian_ids[start, end): the block stages it through
// shared memory in batches of kTileThreads (each thread loads one entry and calls
// stage(slot, gaussian) to stage what its visitor reads besides the geometry), then each
// thread composites its pixel (pfx, pfy) Gaussian by Gaussian and calls
// composite(slot, index, alpha, t) for each one it composites: its staging slot, its index in
// gaussian_ids, its alpha and the transmittance in front of it.
// Returns the pixel's transmittance left.
// kLanesStayConverged: a finished pixel's thread keeps walking the batch and composite() is
// called for every slot (alpha 0 where nothing is composited), so that it may use warp
// collectives; otherwise a finished thread leaves at once.
template <bool kLanesStayConverged, typename Stage, typename Composite>
__device__ __forceinline__ float CompositeTile(int start, int end, float pfx, float pfy, bool inside,
                                               const int* __restrict__ gaussian_ids,
                                               const float* __restrict__ means2d,
                                               const float* __restrict__ conics,
                                               const float* __restrict__ opacities, Stage&& stage,
                                               Composite&& composite) {
  __shared__ float2 s_mean[kTileThreads];
  __shared__ float4 s_conic_opacity[kTileThreads];
  const int tid = threadIdx.y * kTileSize + threadIdx.x;
  float t = 1.f;
  bool done = !inside;
  for (int batch = start; batch < end; batch += kTileThreads) {
    // Stop when every pixel of the tile is done; also the barrier before restaging.
    if (__syncthreads_count(done) == kTileThreads) break;
    const int idx = batch + tid;
    if (idx < end) {
      const int g = gaussian_ids[idx];
      s_mean[tid] = make_float2(means2d[2 * g], means2d[2 * g + 1]);
      s_conic_opacity[tid] = make_float4(conics[3 * g], conics[3 * g + 1], conics[3 * g + 2], opacities[g]);
      stage(tid, g);
    }
    __syncthreads();
    const int count = min(kTileThreads, end - batch);
    for (int j = 0; j < count && (kLanesStayConverged || !done); ++j) {
      float alpha = 0.f;
      const float t_front = t;
      if (!done) {
        const float4 co = s_conic_opacity[j];
        const float sigma = ConicSigma(co, s_mean[j].x - pfx, s_mean[j].y - pfy);
        // The negated tests keep what the forward pass always did with a NaN (go on, as the CPU).
        if (!(sigma < 0.f)) {
          const float a = fminf(kAlphaMax, co.w * __expf(-sigma));
          if (!(a < kAlphaMin)) {
            const float t_next = t * (1.f - a);
            if (t_next < kTransmittanceMin) {
              done = true;  // this Gaussian is not composited, nor any behind it
              if constexpr (!kLanesStayConverged) break;
            } else {
              // Called here when lanes may part, so the forward pass pays nothing for sharing.
              if constexpr (!kLanesStayConverged) composite(j, batch + j, a, t);
              alpha = a;
              t = t_next;
            }
          }
        }
      }
      // Called by every lane at one place, with alpha 0 where nothing was composited.
      if constexpr (kLanesStayConverged) composite(j, batch + j, alpha, t_front);
    }
  }
  return t;
}

}  // namespace cuda
}  // namespace salientgs
