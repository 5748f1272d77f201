// SPDX-License-Identifier: BSD-3-Clause
// Rasterization forward: one block per 16x16 tile, one thread per pixel, compositing the tile's
// sorted list front to back (composite.cuh; design doc section 4).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/raster_config.h"
#include "cuda/include/gs_cuda/rasterize.h"
#include "cuda/raster/composite.cuh"

namespace salientgs {
namespace cuda {
namespace {

__global__ void __launch_bounds__(kTileThreads)
    RasterizeForwardKernel(int width, int height, int grid_x, float3 background,
                           const float* __restrict__ means2d,       // [N, 2]
                           const float* __restrict__ conics,        // [N, 3]
                           const float* __restrict__ opacities,     // [N]
                           const float* __restrict__ colors,        // [N, 3]
                           const int* __restrict__ tile_ranges,     // [T, 2]
                           const int* __restrict__ gaussian_ids,    // [P]
                           float* __restrict__ image,               // [H, W, 3]
                           float* __restrict__ alpha_out,           // [H, W] or null
                           float* __restrict__ final_t,             // [H, W]
                           int* __restrict__ last_contributor) {    // [H, W]
  const int tile = blockIdx.y * grid_x + blockIdx.x;
  const int px = blockIdx.x * kTileSize + threadIdx.x;
  const int py = blockIdx.y * kTileSize + threadIdx.y;
  const bool inside = px < width && py < height;
  const int start = tile_ranges[2 * tile], end = tile_ranges[2 * tile + 1];

  __shared__ float3 s_color[kTileThreads];
  float3 c = make_float3(0.f, 0.f, 0.f);
  int last = start;
  const float t = CompositeTile</*kLanesStayConverged=*/false>(
      start, end, px + 0.5f, py + 0.5f, inside, gaussian_ids, means2d, conics, opacities,
      [&](int slot, int g) { s_color[slot] = make_float3(colors[3 * g], colors[3 * g + 1], colors[3 * g + 2]); },
      [&](int slot, int index, float alpha, float t_front) {
        const float w = alpha * t_front;
        c.x += s_color[slot].x * w;
        c.y += s_color[slot].y * w;
        c.z += s_color[slot].z * w;
        last = index + 1;
      });
  if (!inside) return;
  const int pix = py * width + px;
  image[3 * pix] = c.x + t * background.x;
  image[3 * pix + 1] = c.y + t * background.y;
  image[3 * pix + 2] = c.z + t * background.z;
  if (alpha_out != nullptr) alpha_out[pix] = 1.f - t;
  final_t[pix] = t;
  last_contributor[pix] = last;
}

}  // namespace

void RasterizeForward(const RasterizeInputs& in, const RasterizeOutputs& out, cudaStream_t stream) {
  if (in.width <= 0 || in.height <= 0) return;
  const dim3 grid(CeilDiv(in.width, kTileSize), CeilDiv(in.height, kTileSize));
  const dim3 block(kTileSize, kTileSize);
  RasterizeForwardKernel<<<grid, block, 0, stream>>>(
      in.width, in.height, grid.x, make_float3(in.background[0], in.background[1], in.background[2]), in.means2d,
      in.conics, in.opacities, in.colors, in.tile_ranges, in.gaussian_ids, out.image, out.alpha,
      out.final_transmittance, out.last_contributor);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
