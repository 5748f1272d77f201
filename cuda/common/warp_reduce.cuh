// SPDX-License-Identifier: BSD-3-Clause
// Warp-level sums before atomics: 32 lanes -> 1 atomic (gsplat's cg::reduce; the main reason
// its backward is ~2.3x faster than DGR's per-pixel atomics).
#pragma once

#include <cuda_runtime.h>

namespace salientgs {
namespace cuda {

// Sum over the full warp; every lane must call it (inactive lanes contribute 0).
__device__ __forceinline__ float WarpSum(float v) {
#pragma unroll
  for (int offset = 16; offset > 0; offset >>= 1) v += __shfl_down_sync(0xffffffffu, v, offset);
  return v;  // valid in lane 0
}

// Adds a per-lane array of K values into dst[0..K) with one atomic per value per warp.
template <int K>
__device__ __forceinline__ void WarpSumAtomicAdd(float (&vals)[K], float* dst) {
  const bool lane0 = ((threadIdx.x + blockDim.x * threadIdx.y) & 31) == 0;
#pragma unroll
  for (int k = 0; k < K; ++k) {
    const float s = WarpSum(vals[k]);
    if (lane0 && s != 0.f) atomicAdd(dst + k, s);
  }
}

inline int CeilDiv(long long n, int d) { return static_cast<int>((n + d - 1) / d); }

}  // namespace cuda
}  // namespace salientgs
