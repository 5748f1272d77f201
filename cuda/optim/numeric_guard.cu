// SPDX-License-Identifier: BSD-3-Clause
// Counts non-finite parameters (one atomic per block).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/numeric_guard.h"

namespace salientgs {
namespace cuda {
namespace {

__global__ void CountNonFiniteKernel(int64_t n, const float* __restrict__ data,  // [n]
                                     unsigned long long* __restrict__ count) {   // [1]
  const int64_t i = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  const bool bad = i < n && !isfinite(data[i]);
  const int block_bad = __syncthreads_count(bad);
  if (threadIdx.x == 0 && block_bad > 0) atomicAdd(count, static_cast<unsigned long long>(block_bad));
}

}  // namespace

void CountNonFinite(int64_t n, const float* data, unsigned long long* count, cudaStream_t stream) {
  if (n == 0) return;
  constexpr int kBlock = 256;
  CountNonFiniteKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(n, data, count);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
