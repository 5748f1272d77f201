// SPDX-License-Identifier: BSD-3-Clause
// Error attribution for importance-guided MCMC: the forward pass's compositing walk
// (composite.cuh), adding per composited Gaussian w times the pixel's phi_hi / phi_lo and w itself, with
// w = 1 per hit or its blend weight T * alpha. The CPU twin is gs_trainer/render/cpu/importance.h.
// Runs for K views every few hundred iterations, so it re-walks the lists rather than burdening
// the training forward pass; per-Gaussian sums are warp-reduced before one atomic per value.
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/raster_config.h"
#include "cuda/include/gs_cuda/rasterize.h"
#include "cuda/raster/composite.cuh"

namespace salientgs {
namespace cuda {
namespace {

__global__ void __launch_bounds__(kTileThreads)
    AccumulateImportanceKernel(int width, int height, int grid_x, bool blend_weight,
                               const float* __restrict__ means2d,     // [N, 2]
                               const float* __restrict__ conics,      // [N, 3]
                               const float* __restrict__ opacities,   // [N]
                               const int* __restrict__ tile_ranges,   // [T, 2]
                               const int* __restrict__ gaussian_ids,  // [P]
                               const float* __restrict__ phi_hi,      // [H, W]
                               const float* __restrict__ phi_lo,      // [H, W]
                               float* __restrict__ sums) {            // [N, 3] added: (w phi_hi, w phi_lo, w)
  const int tile = blockIdx.y * grid_x + blockIdx.x;
  const int px = blockIdx.x * kTileSize + threadIdx.x;
  const int py = blockIdx.y * kTileSize + threadIdx.y;
  const bool inside = px < width && py < height;
  const int start = tile_ranges[2 * tile], end = tile_ranges[2 * tile + 1];
  const float hi = inside ? phi_hi[py * width + px] : 0.f;
  const float lo = inside ? phi_lo[py * width + px] : 0.f;

  __shared__ int s_id[kTileThreads];
  // Lanes stay converged (finished pixels add 0) so that the warp sums are whole.
  CompositeTile</*kLanesStayConverged=*/true>(
      start, end, px + 0.5f, py + 0.5f, inside, gaussian_ids, means2d, conics, opacities,
      [&](int slot, int g) { s_id[slot] = g; },
      [&](int slot, int /*index*/, float alpha, float t_front) {
        const float w = alpha > 0.f ? (blend_weight ? alpha * t_front : 1.f) : 0.f;
        float vals[3] = {w * hi, w * lo, w};
        WarpSumAtomicAdd<3>(vals, sums + 3 * s_id[slot]);
      });
}

}  // namespace

void AccumulateImportance(const RasterizeInputs& in, const float* phi_hi, const float* phi_lo, bool blend_weight,
                          float* sums, cudaStream_t stream) {
  if (in.width <= 0 || in.height <= 0) return;
  const dim3 grid(CeilDiv(in.width, kTileSize), CeilDiv(in.height, kTileSize));
  const dim3 block(kTileSize, kTileSize);
  AccumulateImportanceKernel<<<grid, block, 0, stream>>>(in.width, in.height, grid.x, blend_weight, in.means2d, in.conics,
                                                         in.opacities, in.tile_ranges, in.gaussian_ids, phi_hi,
                                                         phi_lo, sums);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
