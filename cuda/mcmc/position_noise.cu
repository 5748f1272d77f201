// SPDX-License-Identifier: BSD-3-Clause
// SGLD position noise of 3DGS-MCMC (design doc section 9.3) with the counter-based normal
// generator of docs/design/backend.md, so the CPU and GPU backends draw identical noise.
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/gaussian_math.cuh"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/mcmc.h"

namespace salientgs {
namespace cuda {
namespace {

__device__ __forceinline__ uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Box-Muller on two 24-bit uniforms from one 64-bit hash (full-precision logf/cosf, not the intrinsics).
__device__ __forceinline__ float NoiseNormal(uint64_t key, uint64_t i, int axis) {
  const uint64_t h = SplitMix64(key + 3 * i + axis);
  const float u1 = (static_cast<float>(h >> 40) + 0.5f) * (1.0f / 16777216.0f);
  const float u2 = (static_cast<float>(h & 0xFFFFFFull) + 0.5f) * (1.0f / 16777216.0f);
  return sqrtf(-2.0f * logf(u1)) * cosf(6.2831853071795864769f * u2);
}

__global__ void PositionNoiseKernel(int n, PositionNoiseParams prm, uint64_t key,
                                    const float* __restrict__ quats,           // [N, 4]
                                    const float* __restrict__ log_scales,      // [N, 3]
                                    const float* __restrict__ opacity_logits,  // [N]
                                    float* __restrict__ means) {               // [N, 3]
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  const float4 q = make_float4(quats[4 * i], quats[4 * i + 1], quats[4 * i + 2], quats[4 * i + 3]);
  const float qn2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
  if (!(qn2 > 0.f)) return;
  const float o = Sigmoid(opacity_logits[i]);
  const float w = Sigmoid(-prm.gate_k * (o - prm.gate_t)) * prm.scale;
  float norm;
  const Mat3 rot = QuatToRotmat(NormalizeQuat(q, &norm));
  const float s2[3] = {expf(2.f * log_scales[3 * i]), expf(2.f * log_scales[3 * i + 1]),
                       expf(2.f * log_scales[3 * i + 2])};
  const float3 eps = make_float3(w * NoiseNormal(key, i, 0), w * NoiseNormal(key, i, 1), w * NoiseNormal(key, i, 2));
  // Sigma eps = R diag(s^2) R^T eps
  float3 local = TMul(rot, eps);
  local.x *= s2[0];
  local.y *= s2[1];
  local.z *= s2[2];
  const float3 delta = Mul(rot, local);
  means[3 * i] += delta.x;
  means[3 * i + 1] += delta.y;
  means[3 * i + 2] += delta.z;
}

}  // namespace

void AddPositionNoise(int n, const PositionNoiseParams& params, const float* quats, const float* log_scales,
                      const float* opacity_logits, float* means, cudaStream_t stream) {
  if (n == 0) return;
  // The per-call part of the hash, as in the CPU reference: splitmix64(seed ^ splitmix64(counter)).
  auto host_splitmix = [](uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
  };
  const uint64_t key = host_splitmix(params.seed ^ host_splitmix(params.counter));
  constexpr int kBlock = 256;
  PositionNoiseKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(n, params, key, quats, log_scales, opacity_logits,
                                                                  means);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
