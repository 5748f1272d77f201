// SPDX-License-Identifier: BSD-3-Clause
// L1 photometric term and the MCMC opacity/scale regularisers (design doc section 7).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/include/gs_cuda/loss.h"
#include "cuda/loss/block_reduce.cuh"

namespace salientgs {
namespace cuda {
namespace {

__global__ void L1Kernel(long long count, const float* __restrict__ image,  // [H, W, 3]
                         const float* __restrict__ target,                 // [H, W, 3]
                         float scale, double* __restrict__ sum_abs,        // [1]
                         float* __restrict__ v_image) {                    // [H, W, 3] or null
  const long long i = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  float abs_diff = 0.f;
  if (i < count) {
    const float d = image[i] - target[i];
    abs_diff = fabsf(d);
    if (v_image != nullptr) v_image[i] += d > 0.f ? scale : (d < 0.f ? -scale : 0.f);
  }
  BlockSumAtomicAdd(abs_diff, sum_abs);
}

__global__ void RegularizerKernel(int n, const float* __restrict__ opacity_logits,  // [N]
                                  const float* __restrict__ log_scales,             // [N, 3]
                                  float opacity_weight, float scale_weight,
                                  double* __restrict__ sum_opacity,                  // [1]
                                  double* __restrict__ sum_scale,                    // [1]
                                  float* __restrict__ v_opacity_logits,              // [N]
                                  float* __restrict__ v_log_scales) {                // [N, 3]
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  float o = 0.f, s_sum = 0.f;
  if (i < n) {
    o = 1.f / (1.f + expf(-opacity_logits[i]));
    v_opacity_logits[i] += opacity_weight * o * (1.f - o);
#pragma unroll
    for (int a = 0; a < 3; ++a) {
      const float s = expf(log_scales[3 * i + a]);
      s_sum += s;
      v_log_scales[3 * i + a] += scale_weight * s;
    }
  }
  BlockSumAtomicAdd(o, sum_opacity);
  BlockSumAtomicAdd(s_sum, sum_scale);
}

}  // namespace

void L1Loss(const float* image, const float* target, int width, int height, float scale, double* sum_abs,
            float* v_image, cudaStream_t stream) {
  const long long count = 3ll * width * height;
  if (count == 0) return;
  constexpr int kBlock = 256;
  L1Kernel<<<CeilDiv(count, kBlock), kBlock, 0, stream>>>(count, image, target, scale, sum_abs, v_image);
  CUDA_CHECK_LAUNCH();
}

void RegularizerLoss(int n, const float* opacity_logits, const float* log_scales, float opacity_weight,
                     float scale_weight, double* sum_opacity, double* sum_scale, float* v_opacity_logits,
                     float* v_log_scales, cudaStream_t stream) {
  if (n == 0) return;
  constexpr int kBlock = 256;
  RegularizerKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(n, opacity_logits, log_scales, opacity_weight,
                                                                scale_weight, sum_opacity, sum_scale,
                                                                v_opacity_logits, v_log_scales);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
