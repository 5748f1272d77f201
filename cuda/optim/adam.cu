// SPDX-License-Identifier: BSD-3-Clause
// Fused Adam: one pass reads (param, grad, m, v) and writes (param, m, v), one thread per element
// (memory bound; coalesced 4-byte accesses).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/adam.h"

namespace salientgs {
namespace cuda {
namespace {

__device__ __forceinline__ void AdamElement(float* p, float g, float* m, float* v, const AdamScalars& a) {
  const float mm = a.beta1 * *m + (1.f - a.beta1) * g;
  const float vv = a.beta2 * *v + (1.f - a.beta2) * g * g;
  *m = mm;
  *v = vv;
  *p -= a.lr * (mm / a.bias_correction1) / (sqrtf(vv / a.bias_correction2) + a.eps);
}

__global__ void AdamKernel(int64_t n, float* __restrict__ params,    // [n]
                           const float* __restrict__ grads,          // [n]
                           float* __restrict__ m,                    // [n]
                           float* __restrict__ v,                    // [n]
                           AdamScalars scalars, int period, int head, AdamScalars head_scalars) {
  const int64_t i = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (i >= n) return;
  const bool is_head = period > 0 && (i % period) < head;
  AdamElement(params + i, grads[i], m + i, v + i, is_head ? head_scalars : scalars);
}

}  // namespace

void AdamStep(int64_t n, float* params, const float* grads, float* m, float* v, const AdamScalars& scalars,
              int period, int head, const AdamScalars& head_scalars, cudaStream_t stream) {
  if (n == 0) return;
  constexpr int kBlock = 256;
  AdamKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(n, params, grads, m, v, scalars, period, head,
                                                         head_scalars);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
