// SPDX-License-Identifier: BSD-3-Clause
// Rasterization forward: one block per 16x16 tile, one thread per pixel; the block walks the
// tile's sorted list in batches of 256 staged through shared memory (design doc section 4).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/raster_config.h"
#include "cuda/include/gs_cuda/rasterize.h"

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
  const int tid = threadIdx.y * kTileSize + threadIdx.x;
  const int px = blockIdx.x * kTileSize + threadIdx.x;
  const int py = blockIdx.y * kTileSize + threadIdx.y;
  const bool inside = px < width && py < height;
  const float pfx = px + 0.5f, pfy = py + 0.5f;
  const int start = tile_ranges[2 * tile], end = tile_ranges[2 * tile + 1];

  __shared__ float2 s_mean[kTileThreads];
  __shared__ float4 s_conic_opacity[kTileThreads];
  __shared__ float3 s_color[kTileThreads];

  float t = 1.f;
  float3 c = make_float3(0.f, 0.f, 0.f);
  int last = start;
  bool done = !inside;
  for (int batch = start; batch < end; batch += kTileThreads) {
    // Stop when every pixel of the tile is done.
    if (__syncthreads_count(done) == kTileThreads) break;
    const int idx = batch + tid;
    if (idx < end) {
      const int g = gaussian_ids[idx];
      s_mean[tid] = make_float2(means2d[2 * g], means2d[2 * g + 1]);
      s_conic_opacity[tid] = make_float4(conics[3 * g], conics[3 * g + 1], conics[3 * g + 2], opacities[g]);
      s_color[tid] = make_float3(colors[3 * g], colors[3 * g + 1], colors[3 * g + 2]);
    }
    __syncthreads();
    const int count = min(kTileThreads, end - batch);
    for (int j = 0; j < count && !done; ++j) {
      const float4 co = s_conic_opacity[j];
      const float dx = s_mean[j].x - pfx, dy = s_mean[j].y - pfy;
      const float sigma = 0.5f * (co.x * dx * dx + co.z * dy * dy) + co.y * dx * dy;
      if (sigma < 0.f) continue;
      const float alpha = fminf(kAlphaMax, co.w * __expf(-sigma));
      if (alpha < kAlphaMin) continue;
      const float t_next = t * (1.f - alpha);
      if (t_next < kTransmittanceMin) {
        done = true;
        break;
      }
      const float w = alpha * t;
      c.x += s_color[j].x * w;
      c.y += s_color[j].y * w;
      c.z += s_color[j].z * w;
      t = t_next;
      last = batch + j + 1;
    }
  }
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
