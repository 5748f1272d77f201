// SPDX-License-Identifier: BSD-3-Clause
// Shared pieces of the fused SSIM kernels: the window and the halo tile geometry.
#pragma once

#include <cuda_runtime.h>

#include "cuda/include/gs_cuda/loss.h"

namespace salientgs {
namespace cuda {

constexpr int kSsimTile = 16;
constexpr int kSsimHalo = kSsimTile + 2 * kSsimRadius;  // 26 rows/cols of input per 16x16 tile
constexpr float kSsimC1 = 0.01f * 0.01f;
constexpr float kSsimC2 = 0.03f * 0.03f;

// Fills w[0..11) with the normalised Gaussian window (sigma 1.5); call with all threads, then sync.
__device__ __forceinline__ void LoadSsimWindow(float* w /*[11] shared*/) {
  const int tid = threadIdx.y * blockDim.x + threadIdx.x;
  if (tid == 0) {
    float sum = 0.f;
    for (int k = 0; k < kSsimWindow; ++k) {
      const float d = static_cast<float>(k - kSsimRadius);
      w[k] = expf(-d * d / (2.f * 1.5f * 1.5f));
      sum += w[k];
    }
    for (int k = 0; k < kSsimWindow; ++k) w[k] /= sum;
  }
}

// A window centre (x, y) is valid when the whole 11x11 window lies inside the image.
__device__ __forceinline__ bool ValidSsimCentre(int x, int y, int width, int height) {
  return x >= kSsimRadius && x < width - kSsimRadius && y >= kSsimRadius && y < height - kSsimRadius;
}

}  // namespace cuda
}  // namespace salientgs
