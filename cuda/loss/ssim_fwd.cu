// SPDX-License-Identifier: BSD-3-Clause
// Fused SSIM forward ("valid" windows): one 16x16 block of window centres per tile, the 26x26
// input halo staged in shared memory, a horizontal then a vertical 11-tap pass for the five
// moments, then S and its partial derivatives per centre (design doc section 7; fused-ssim's scheme).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/loss/block_reduce.cuh"
#include "cuda/loss/ssim_common.cuh"

namespace salientgs {
namespace cuda {
namespace {

__global__ void __launch_bounds__(kSsimTile* kSsimTile)
    SsimForwardKernel(int width, int height, const float* __restrict__ image,  // [H, W, 3]
                      const float* __restrict__ target,                        // [H, W, 3]
                      double* __restrict__ sum_ssim,                           // [1]
                      float* __restrict__ partials) {                          // [3, 3, H, W]
  __shared__ float s_w[kSsimWindow];
  __shared__ float s_x[kSsimHalo][kSsimHalo + 1];
  __shared__ float s_y[kSsimHalo][kSsimHalo + 1];
  __shared__ float s_h[5][kSsimHalo][kSsimTile];
  LoadSsimWindow(s_w);
  const int tid = threadIdx.y * kSsimTile + threadIdx.x;
  const int x0 = blockIdx.x * kSsimTile - kSsimRadius;
  const int y0 = blockIdx.y * kSsimTile - kSsimRadius;
  const int cx = blockIdx.x * kSsimTile + threadIdx.x;
  const int cy = blockIdx.y * kSsimTile + threadIdx.y;
  const bool valid = ValidSsimCentre(cx, cy, width, height);
  const long long plane = static_cast<long long>(width) * height;
  float ssim_acc = 0.f;

  for (int c = 0; c < 3; ++c) {
    __syncthreads();
    for (int k = tid; k < kSsimHalo * kSsimHalo; k += kSsimTile * kSsimTile) {
      const int r = k / kSsimHalo, col = k % kSsimHalo;
      const int gx = x0 + col, gy = y0 + r;
      const bool in = gx >= 0 && gx < width && gy >= 0 && gy < height;
      const long long idx = (static_cast<long long>(gy) * width + gx) * 3 + c;
      s_x[r][col] = in ? image[idx] : 0.f;
      s_y[r][col] = in ? target[idx] : 0.f;
    }
    __syncthreads();
    for (int k = tid; k < kSsimHalo * kSsimTile; k += kSsimTile * kSsimTile) {
      const int r = k / kSsimTile, col = k % kSsimTile;
      float mx = 0.f, my = 0.f, xx = 0.f, yy = 0.f, xy = 0.f;
#pragma unroll
      for (int t = 0; t < kSsimWindow; ++t) {
        const float w = s_w[t], a = s_x[r][col + t], b = s_y[r][col + t];
        mx += w * a;
        my += w * b;
        xx += w * a * a;
        yy += w * b * b;
        xy += w * a * b;
      }
      s_h[0][r][col] = mx;
      s_h[1][r][col] = my;
      s_h[2][r][col] = xx;
      s_h[3][r][col] = yy;
      s_h[4][r][col] = xy;
    }
    __syncthreads();
    if (cx >= width || cy >= height) continue;
    float m[5] = {0.f, 0.f, 0.f, 0.f, 0.f};
#pragma unroll
    for (int t = 0; t < kSsimWindow; ++t) {
#pragma unroll
      for (int q = 0; q < 5; ++q) m[q] += s_w[t] * s_h[q][threadIdx.y + t][threadIdx.x];
    }
    float d_mu = 0.f, d_xx = 0.f, d_xy = 0.f;
    if (valid) {
      const float mu_x = m[0], mu_y = m[1];
      const float var_x = m[2] - mu_x * mu_x, var_y = m[3] - mu_y * mu_y, cov = m[4] - mu_x * mu_y;
      const float a1 = 2.f * mu_x * mu_y + kSsimC1, a2 = 2.f * cov + kSsimC2;
      const float b1 = mu_x * mu_x + mu_y * mu_y + kSsimC1, b2 = var_x + var_y + kSsimC2;
      const float s = (a1 * a2) / (b1 * b2);
      ssim_acc += s;
      // Partials treating (mu_x, var_x, cov) as independent, then the moment definitions folded in:
      // var_x = E[x^2] - mu_x^2, cov = E[xy] - mu_x mu_y.
      const float ds_dmu = 2.f * mu_y * a2 / (b1 * b2) - 2.f * mu_x * s / b1;
      const float ds_dvar = -s / b2;
      const float ds_dcov = 2.f * a1 / (b1 * b2);
      d_mu = ds_dmu - 2.f * mu_x * ds_dvar - mu_y * ds_dcov;
      d_xx = ds_dvar;
      d_xy = ds_dcov;
    }
    const long long p = static_cast<long long>(cy) * width + cx;
    partials[(0 * 3 + c) * plane + p] = d_mu;
    partials[(1 * 3 + c) * plane + p] = d_xx;
    partials[(2 * 3 + c) * plane + p] = d_xy;
  }
  BlockSumAtomicAdd(ssim_acc, sum_ssim);
}

}  // namespace

void SsimForward(const float* image, const float* target, int width, int height, double* sum_ssim,
                 float* partials, cudaStream_t stream) {
  THROW_CHECK_MSG(width >= kSsimWindow && height >= kSsimWindow,
                  "SSIM with valid windows needs images of at least 11x11 pixels, got " << width << "x" << height);
  const dim3 grid(CeilDiv(width, kSsimTile), CeilDiv(height, kSsimTile));
  const dim3 block(kSsimTile, kSsimTile);
  SsimForwardKernel<<<grid, block, 0, stream>>>(width, height, image, target, sum_ssim, partials);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
