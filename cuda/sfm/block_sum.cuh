// SPDX-License-Identifier: BSD-3-Clause
// Block-wide sums of K doubles (one pair's form per block): warp shuffles,
// then one shared row per warp; deterministic for a given launch shape.
#pragma once

#include <cuda_runtime.h>

namespace salientgs {
namespace cuda {

// Every thread of the block must call it; thread k < K writes out[k].
template <int K, int kBlock>
__device__ __forceinline__ void BlockSumToGlobal(double (&values)[K], double* __restrict__ out) {
  static_assert(kBlock % 32 == 0 && K <= kBlock, "one thread per output value");
  __shared__ double partial[kBlock / 32][K];
  const int lane = threadIdx.x & 31, warp = threadIdx.x >> 5;
#pragma unroll
  for (int k = 0; k < K; ++k) {
    double v = values[k];
#pragma unroll
    for (int offset = 16; offset > 0; offset >>= 1) v += __shfl_down_sync(0xffffffffu, v, offset);
    if (lane == 0) partial[warp][k] = v;
  }
  __syncthreads();
  if (threadIdx.x < K) {
    double s = 0;
#pragma unroll
    for (int w = 0; w < kBlock / 32; ++w) s += partial[w][threadIdx.x];
    out[threadIdx.x] = s;
  }
}

}  // namespace cuda
}  // namespace salientgs
