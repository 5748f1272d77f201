// SPDX-License-Identifier: BSD-3-Clause
// Rasterization backward: per pixel back to front from the saved final transmittance, each
// Gaussian's gradient summed over the warp (32 pixels) before one atomic per value
// (design doc section 5.1; gsplat's reduction, gsplat's zeroing of clamped-alpha geometry grads).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/raster_config.h"
#include "cuda/include/gs_cuda/rasterize.h"
#include "cuda/raster/composite.cuh"

namespace salientgs {
namespace cuda {
namespace {

__global__ void __launch_bounds__(kTileThreads)
    RasterizeBackwardKernel(int width, int height, int grid_x, float3 background,
                            const float* __restrict__ means2d,           // [N, 2]
                            const float* __restrict__ conics,            // [N, 3]
                            const float* __restrict__ opacities,         // [N]
                            const float* __restrict__ colors,            // [N, 3]
                            const int* __restrict__ tile_ranges,         // [T, 2]
                            const int* __restrict__ gaussian_ids,        // [P]
                            const float* __restrict__ final_t,           // [H, W]
                            const int* __restrict__ last_contributor,    // [H, W]
                            const float* __restrict__ v_image,           // [H, W, 3]
                            const float* __restrict__ v_alpha_img,       // [H, W] or null
                            float* __restrict__ v_means2d,               // [N, 2] added
                            float* __restrict__ v_conics,                // [N, 3] added
                            float* __restrict__ v_opacities,             // [N] added
                            float* __restrict__ v_colors) {              // [N, 3] added
  const int tile = blockIdx.y * grid_x + blockIdx.x;
  const int tid = threadIdx.y * kTileSize + threadIdx.x;
  const int px = blockIdx.x * kTileSize + threadIdx.x;
  const int py = blockIdx.y * kTileSize + threadIdx.y;
  const bool inside = px < width && py < height;
  const int pix = py * width + px;
  const float pfx = px + 0.5f, pfy = py + 0.5f;
  const int start = tile_ranges[2 * tile];

  __shared__ int s_id[kTileThreads];
  __shared__ float2 s_mean[kTileThreads];
  __shared__ float4 s_conic_opacity[kTileThreads];
  __shared__ float3 s_color[kTileThreads];
  __shared__ int s_max_last;

  const float t_final = inside ? final_t[pix] : 1.f;
  const int last = inside ? last_contributor[pix] : start;
  float3 v_c = make_float3(0.f, 0.f, 0.f);
  float v_a = 0.f;
  if (inside) {
    v_c = make_float3(v_image[3 * pix], v_image[3 * pix + 1], v_image[3 * pix + 2]);
    if (v_alpha_img != nullptr) v_a = v_alpha_img[pix];
  }
  const float bg_dot = background.x * v_c.x + background.y * v_c.y + background.z * v_c.z;
  if (tid == 0) s_max_last = start;
  __syncthreads();
  atomicMax(&s_max_last, last);
  __syncthreads();
  const int block_end = s_max_last;

  float t = t_final;
  float3 buf = make_float3(0.f, 0.f, 0.f);
  for (int batch_end = block_end; batch_end > start; batch_end -= kTileThreads) {
    __syncthreads();  // the previous batch is fully consumed
    const int idx_load = batch_end - 1 - tid;
    if (idx_load >= start) {
      const int g = gaussian_ids[idx_load];
      s_id[tid] = g;
      s_mean[tid] = make_float2(means2d[2 * g], means2d[2 * g + 1]);
      s_conic_opacity[tid] = make_float4(conics[3 * g], conics[3 * g + 1], conics[3 * g + 2], opacities[g]);
      s_color[tid] = make_float3(colors[3 * g], colors[3 * g + 1], colors[3 * g + 2]);
    }
    __syncthreads();
    const int count = min(kTileThreads, batch_end - start);
    for (int j = 0; j < count; ++j) {
      const int idx = batch_end - 1 - j;
      bool valid = inside && idx < last;
      float vals[9] = {0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f};
      if (valid) {
        const float4 co = s_conic_opacity[j];
        const float dx = s_mean[j].x - pfx, dy = s_mean[j].y - pfy;
        const float sigma = ConicSigma(co, dx, dy);
        const float vis = __expf(-sigma);
        const float raw_alpha = co.w * vis;
        const float alpha = fminf(kAlphaMax, raw_alpha);
        valid = sigma >= 0.f && alpha >= kAlphaMin;
        if (valid) {
          const float ra = 1.f / (1.f - alpha);
          t *= ra;  // transmittance in front of this Gaussian
          const float w = alpha * t;
          const float3 col = s_color[j];
          vals[6] = w * v_c.x;
          vals[7] = w * v_c.y;
          vals[8] = w * v_c.z;
          float v_alpha = (col.x * t - buf.x * ra) * v_c.x + (col.y * t - buf.y * ra) * v_c.y +
                          (col.z * t - buf.z * ra) * v_c.z;
          v_alpha += t_final * ra * (v_a - bg_dot);
          buf.x += col.x * w;
          buf.y += col.y * w;
          buf.z += col.z * w;
          if (raw_alpha <= kAlphaMax) {
            const float v_sigma = -raw_alpha * v_alpha;
            vals[0] = v_sigma * (co.x * dx + co.y * dy);  // v_mean2d
            vals[1] = v_sigma * (co.y * dx + co.z * dy);
            vals[2] = 0.5f * v_sigma * dx * dx;  // v_conic (a, b, c)
            vals[3] = v_sigma * dx * dy;
            vals[4] = 0.5f * v_sigma * dy * dy;
            vals[5] = vis * v_alpha;  // v_opacity
          }
        }
      }
      if (!__any_sync(0xffffffffu, valid)) continue;
      const int g = s_id[j];
      const bool lane0 = (tid & 31) == 0;
#pragma unroll
      for (int k = 0; k < 9; ++k) vals[k] = WarpSum(vals[k]);
      if (lane0) {
        atomicAdd(v_means2d + 2 * g, vals[0]);
        atomicAdd(v_means2d + 2 * g + 1, vals[1]);
        atomicAdd(v_conics + 3 * g, vals[2]);
        atomicAdd(v_conics + 3 * g + 1, vals[3]);
        atomicAdd(v_conics + 3 * g + 2, vals[4]);
        atomicAdd(v_opacities + g, vals[5]);
        atomicAdd(v_colors + 3 * g, vals[6]);
        atomicAdd(v_colors + 3 * g + 1, vals[7]);
        atomicAdd(v_colors + 3 * g + 2, vals[8]);
      }
    }
  }
}

}  // namespace

void RasterizeBackward(const RasterizeInputs& in, const float* final_transmittance, const int* last_contributor,
                       const float* v_image, const float* v_alpha, const RasterizeGradients& grads,
                       cudaStream_t stream) {
  if (in.width <= 0 || in.height <= 0) return;
  const dim3 grid(CeilDiv(in.width, kTileSize), CeilDiv(in.height, kTileSize));
  const dim3 block(kTileSize, kTileSize);
  RasterizeBackwardKernel<<<grid, block, 0, stream>>>(
      in.width, in.height, grid.x, make_float3(in.background[0], in.background[1], in.background[2]), in.means2d,
      in.conics, in.opacities, in.colors, in.tile_ranges, in.gaussian_ids, final_transmittance, last_contributor,
      v_image, v_alpha, grads.v_means2d, grads.v_conics, grads.v_opacities, grads.v_colors);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
