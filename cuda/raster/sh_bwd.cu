// SPDX-License-Identifier: BSD-3-Clause
// SH colour backward: coefficients, view direction -> mean, camera centre -> view matrix
// (design doc sections 5.3, 5.4 and 6). One thread per visible Gaussian.
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/raster_config.h"
#include "cuda/include/gs_cuda/sh.h"
#include "cuda/raster/sh_basis.cuh"

namespace salientgs {
namespace cuda {
namespace {

__global__ void ShBackwardKernel(int n, int num_coeffs, int degree, RasterCamera cam,
                                 const float* __restrict__ means,     // [N, 3]
                                 const float* __restrict__ sh,        // [N, K, 3]
                                 const int* __restrict__ radii,       // [N, 2]
                                 const float* __restrict__ v_colors,  // [N, 3]
                                 float* __restrict__ v_sh,            // [N, K, 3] added
                                 float* __restrict__ v_means,         // [N, 3] added
                                 float* __restrict__ v_viewmat) {     // [16] added, or null
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  const bool active = i < n && radii[2 * i] > 0 && radii[2 * i + 1] > 0;
  float v_view[12];
#pragma unroll
  for (int k = 0; k < 12; ++k) v_view[k] = 0.f;
  if (active) {
    const float3 center = CameraCenter(cam.viewmat);
    const float3 d_raw = make_float3(means[3 * i] - center.x, means[3 * i + 1] - center.y,
                                     means[3 * i + 2] - center.z);
    const float inv_norm = rsqrtf(fmaxf(Dot(d_raw, d_raw), 1e-30f));
    const float3 d = make_float3(d_raw.x * inv_norm, d_raw.y * inv_norm, d_raw.z * inv_norm);
    float basis[kMaxShCoeffs];
    ShBasis(degree, d, basis);
    const int active_coeffs = (degree + 1) * (degree + 1);
    const long long base = static_cast<long long>(i) * num_coeffs * 3;
    // Recompute the unclamped colour: the gradient is zero on clamped channels.
    float rgb[3] = {0.5f, 0.5f, 0.5f};
    for (int k = 0; k < active_coeffs; ++k) {
#pragma unroll
      for (int c = 0; c < 3; ++c) rgb[c] += basis[k] * sh[base + 3 * k + c];
    }
    float vc[3];
#pragma unroll
    for (int c = 0; c < 3; ++c) vc[c] = rgb[c] < 0.f ? 0.f : v_colors[3 * i + c];
    float w[kMaxShCoeffs];
    for (int k = 0; k < active_coeffs; ++k) {
      w[k] = 0.f;
#pragma unroll
      for (int c = 0; c < 3; ++c) {
        v_sh[base + 3 * k + c] += basis[k] * vc[c];
        w[k] += sh[base + 3 * k + c] * vc[c];
      }
    }
    if (degree > 0) {
      const float3 v_dn = ShBasisVjp(degree, d, w);
      const float proj = Dot(v_dn, d);
      // Normalisation Jacobian (I - d d^T) / |d|.
      const float vd[3] = {(v_dn.x - proj * d.x) * inv_norm, (v_dn.y - proj * d.y) * inv_norm,
                           (v_dn.z - proj * d.z) * inv_norm};
      v_means[3 * i] += vd[0];
      v_means[3 * i + 1] += vd[1];
      v_means[3 * i + 2] += vd[2];
      if (v_viewmat != nullptr) {
        // d = mu + R^T t: v_R[r][c] += t[r] vd[c], v_t[r] += sum_c R[r][c] vd[c].
#pragma unroll
        for (int r = 0; r < 3; ++r) {
          const float t = cam.viewmat[4 * r + 3];
          float acc = 0.f;
#pragma unroll
          for (int c = 0; c < 3; ++c) {
            v_view[4 * r + c] = t * vd[c];
            acc += cam.viewmat[4 * r + c] * vd[c];
          }
          v_view[4 * r + 3] = acc;
        }
      }
    }
  }
  if (v_viewmat != nullptr && degree > 0) WarpSumAtomicAdd<12>(v_view, v_viewmat);
}

}  // namespace

void ShBackward(const DeviceGaussians& g, const RasterCamera& camera, int degree, const int* radii,
                const float* v_colors, const DeviceGaussianGrads& grads, float* v_viewmat, cudaStream_t stream) {
  const int n = g.num_gaussians;
  if (n == 0) return;
  THROW_CHECK_MSG(degree >= 0 && (degree + 1) * (degree + 1) <= g.num_sh_coeffs,
                  "SH degree " << degree << " needs more coefficients than stored (" << g.num_sh_coeffs << ")");
  constexpr int kBlock = 256;
  ShBackwardKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(n, g.num_sh_coeffs, degree, camera, g.means, g.sh,
                                                               radii, v_colors, grads.v_sh, grads.v_means,
                                                               v_viewmat);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
