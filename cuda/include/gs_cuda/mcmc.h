// SPDX-License-Identifier: BSD-3-Clause
// 3DGS-MCMC helpers on device memory (design doc section 9): SGLD position noise and the
// pieces of a population update (relocation / birth) decided on the host.
// Launchers only; compiles without nvcc.
#pragma once

#include <cuda_runtime_api.h>

#include <cstdint>

namespace salientgs {
namespace cuda {

struct PositionNoiseParams {
  float scale = 0.f;     // noise_lr * lr_means
  float gate_k = 100.f;  // w = sigmoid(-gate_k (o - gate_t)) * scale
  float gate_t = 0.005f;
  uint64_t seed = 0;     // eps from the counter-based generator of docs/design/backend.md
  uint64_t counter = 0;
};

// mu_i += Sigma_i (w_i eps_i) with the full covariance Sigma = R diag(s^2) R^T, for i < n.
void AddPositionNoise(int n, const PositionNoiseParams& params, const float* quats /*[N, 4]*/,
                      const float* log_scales /*[N, 3]*/, const float* opacity_logits /*[N]*/,
                      float* means /*[N, 3]*/, cudaStream_t stream);

// For j < count: opacity_logits[idx[j]] = new_logits[j]; log_scales[idx[j]][0..3) += log_scale_deltas[j].
void UpdateOpacityScale(int count, const int64_t* idx /*[count]*/, const float* new_logits /*[count]*/,
                        const float* log_scale_deltas /*[count]*/, float* opacity_logits /*[N]*/,
                        float* log_scales /*[N, 3]*/, cudaStream_t stream);

// For j < count: block[dst[j]][0..width) = block[src[j]][0..width) (sources are never destinations).
void CopyRows(int count, const int64_t* src /*[count]*/, const int64_t* dst /*[count]*/, int width,
              float* block /*[N, width]*/, cudaStream_t stream);

// For j < count: block[idx[j]][0..width) = 0.
void ZeroRows(int count, const int64_t* idx /*[count]*/, int width, float* block /*[N, width]*/,
              cudaStream_t stream);

}  // namespace cuda
}  // namespace salientgs
