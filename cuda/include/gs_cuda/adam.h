// SPDX-License-Identifier: BSD-3-Clause
// Fused Adam step (PyTorch semantics with bias correction; design doc section 8) over one flat
// parameter block in device memory. Launchers only; compiles without nvcc.
#pragma once

#include <cuda_runtime_api.h>

#include <cstdint>

namespace salientgs {
namespace cuda {

// Scalars of one parameter group for one step; bias corrections 1 - beta^t computed on the host in double.
struct AdamScalars {
  float lr = 0.f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-15f;
  float bias_correction1 = 1.f;
  float bias_correction2 = 1.f;
};

// theta -= lr * (m / bc1) / (sqrt(v / bc2) + eps) for n elements after the moment updates.
// Elements whose index i satisfies (i % period) < head use `head_scalars`, the others `scalars`
// (the SH block: period = 3K, head = 3 gives sh_dc its own learning rate). period = 0: all `scalars`.
void AdamStep(int64_t n, float* params /*[n]*/, const float* grads /*[n]*/, float* m /*[n]*/, float* v /*[n]*/,
              const AdamScalars& scalars, int period, int head, const AdamScalars& head_scalars,
              cudaStream_t stream);

}  // namespace cuda
}  // namespace salientgs
