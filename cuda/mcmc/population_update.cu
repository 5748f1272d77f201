// SPDX-License-Identifier: BSD-3-Clause
// Population-update kernels of 3DGS-MCMC relocation and birth (design doc section 9): the host
// decides (dead set, multinomial draws, eq. 9); these apply the index lists on the device.
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/mcmc.h"

namespace salientgs {
namespace cuda {
namespace {

__global__ void UpdateOpacityScaleKernel(int count, const int64_t* __restrict__ idx,         // [count]
                                         const float* __restrict__ new_logits,               // [count]
                                         const float* __restrict__ log_scale_deltas,         // [count]
                                         float* __restrict__ opacity_logits,                 // [N]
                                         float* __restrict__ log_scales) {                   // [N, 3]
  const int j = blockIdx.x * blockDim.x + threadIdx.x;
  if (j >= count) return;
  const int64_t i = idx[j];
  opacity_logits[i] = new_logits[j];
  const float d = log_scale_deltas[j];
  log_scales[3 * i] += d;
  log_scales[3 * i + 1] += d;
  log_scales[3 * i + 2] += d;
}

// One thread per (row, element): coalesced within a row.
__global__ void CopyRowsKernel(int64_t total, int width, const int64_t* __restrict__ src,  // [count]
                               const int64_t* __restrict__ dst,                            // [count]
                               float* __restrict__ block) {                                // [N, width]
  const int64_t k = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (k >= total) return;
  const int64_t j = k / width, e = k % width;
  block[dst[j] * width + e] = block[src[j] * width + e];
}

__global__ void ZeroRowsKernel(int64_t total, int width, const int64_t* __restrict__ idx,  // [count]
                               float* __restrict__ block) {                               // [N, width]
  const int64_t k = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (k >= total) return;
  block[idx[k / width] * width + k % width] = 0.f;
}

constexpr int kBlock = 256;

}  // namespace

void UpdateOpacityScale(int count, const int64_t* idx, const float* new_logits, const float* log_scale_deltas,
                        float* opacity_logits, float* log_scales, cudaStream_t stream) {
  if (count == 0) return;
  UpdateOpacityScaleKernel<<<CeilDiv(count, kBlock), kBlock, 0, stream>>>(count, idx, new_logits, log_scale_deltas,
                                                                          opacity_logits, log_scales);
  CUDA_CHECK_LAUNCH();
}

void CopyRows(int count, const int64_t* src, const int64_t* dst, int width, float* block, cudaStream_t stream) {
  const int64_t total = static_cast<int64_t>(count) * width;
  if (total == 0) return;
  CopyRowsKernel<<<CeilDiv(total, kBlock), kBlock, 0, stream>>>(total, width, src, dst, block);
  CUDA_CHECK_LAUNCH();
}

void ZeroRows(int count, const int64_t* idx, int width, float* block, cudaStream_t stream) {
  const int64_t total = static_cast<int64_t>(count) * width;
  if (total == 0) return;
  ZeroRowsKernel<<<CeilDiv(total, kBlock), kBlock, 0, stream>>>(total, width, idx, block);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
