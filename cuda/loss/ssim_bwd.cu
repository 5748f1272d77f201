// SPDX-License-Identifier: BSD-3-Clause
// Fused SSIM backward: dL/dx(p) = G*g_mu + 2 x(p) G*g_xx + y(p) G*g_xy, the three separable
// 11-tap convolutions of SsimForward's partial maps over a 26x26 halo tile (design doc section 7).
// The window is symmetric, so correlation and convolution agree.
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/loss/ssim_common.cuh"

namespace salientgs {
namespace cuda {
namespace {

__global__ void __launch_bounds__(kSsimTile* kSsimTile)
    SsimBackwardKernel(int width, int height, const float* __restrict__ image,  // [H, W, 3]
                       const float* __restrict__ target,                        // [H, W, 3]
                       const float* __restrict__ partials,                      // [3, 3, H, W]
                       float scale, float* __restrict__ v_image) {              // [H, W, 3] added
  __shared__ float s_w[kSsimWindow];
  __shared__ float s_p[3][kSsimHalo][kSsimHalo + 1];
  __shared__ float s_h[3][kSsimHalo][kSsimTile];
  LoadSsimWindow(s_w);
  const int tid = threadIdx.y * kSsimTile + threadIdx.x;
  const int x0 = blockIdx.x * kSsimTile - kSsimRadius;
  const int y0 = blockIdx.y * kSsimTile - kSsimRadius;
  const int px = blockIdx.x * kSsimTile + threadIdx.x;
  const int py = blockIdx.y * kSsimTile + threadIdx.y;
  const long long plane = static_cast<long long>(width) * height;

  for (int c = 0; c < 3; ++c) {
    __syncthreads();
    for (int k = tid; k < kSsimHalo * kSsimHalo; k += kSsimTile * kSsimTile) {
      const int r = k / kSsimHalo, col = k % kSsimHalo;
      const int gx = x0 + col, gy = y0 + r;
      const bool in = gx >= 0 && gx < width && gy >= 0 && gy < height;
      const long long p = static_cast<long long>(gy) * width + gx;
#pragma unroll
      for (int q = 0; q < 3; ++q) s_p[q][r][col] = in ? partials[(q * 3 + c) * plane + p] : 0.f;
    }
    __syncthreads();
    for (int k = tid; k < kSsimHalo * kSsimTile; k += kSsimTile * kSsimTile) {
      const int r = k / kSsimTile, col = k % kSsimTile;
      float acc[3] = {0.f, 0.f, 0.f};
#pragma unroll
      for (int t = 0; t < kSsimWindow; ++t) {
#pragma unroll
        for (int q = 0; q < 3; ++q) acc[q] += s_w[t] * s_p[q][r][col + t];
      }
#pragma unroll
      for (int q = 0; q < 3; ++q) s_h[q][r][col] = acc[q];
    }
    __syncthreads();
    if (px >= width || py >= height) continue;
    float g[3] = {0.f, 0.f, 0.f};
#pragma unroll
    for (int t = 0; t < kSsimWindow; ++t) {
#pragma unroll
      for (int q = 0; q < 3; ++q) g[q] += s_w[t] * s_h[q][threadIdx.y + t][threadIdx.x];
    }
    const long long idx = (static_cast<long long>(py) * width + px) * 3 + c;
    v_image[idx] += scale * (g[0] + 2.f * image[idx] * g[1] + target[idx] * g[2]);
  }
}

}  // namespace

void SsimBackward(const float* image, const float* target, int width, int height, const float* partials,
                  float scale, float* v_image, cudaStream_t stream) {
  THROW_CHECK_MSG(width >= kSsimWindow && height >= kSsimWindow,
                  "SSIM with valid windows needs images of at least 11x11 pixels, got " << width << "x" << height);
  const dim3 grid(CeilDiv(width, kSsimTile), CeilDiv(height, kSsimTile));
  const dim3 block(kSsimTile, kSsimTile);
  SsimBackwardKernel<<<grid, block, 0, stream>>>(width, height, image, target, partials, scale, v_image);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
