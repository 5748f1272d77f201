// SPDX-License-Identifier: BSD-3-Clause
// Block-wide float sum added atomically into one double (loss accumulators).
#pragma once

#include <cuda_runtime.h>

#include "cuda/common/warp_reduce.cuh"

namespace salientgs {
namespace cuda {

// Every thread of the block must call it; blockDim total must be a multiple of 32 and <= 1024.
// It ends on a barrier, so a kernel may call it again straight away (the scratch is reused).
__device__ __forceinline__ void BlockSumAtomicAdd(float value, double* dst) {
  __shared__ float s_warp[32];
  const int tid = threadIdx.x + blockDim.x * (threadIdx.y + blockDim.y * threadIdx.z);
  const int nthreads = blockDim.x * blockDim.y * blockDim.z;
  value = WarpSum(value);
  if ((tid & 31) == 0) s_warp[tid >> 5] = value;
  __syncthreads();
  if (tid < 32) {
    float v = tid < (nthreads >> 5) ? s_warp[tid] : 0.f;
    v = WarpSum(v);
    if (tid == 0) atomicAdd(dst, static_cast<double>(v));
  }
  __syncthreads();
}

}  // namespace cuda
}  // namespace salientgs
