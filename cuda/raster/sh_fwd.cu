// SPDX-License-Identifier: BSD-3-Clause
// SH colour forward: one thread per visible Gaussian (design doc section 6).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/raster_config.h"
#include "cuda/include/gs_cuda/sh.h"
#include "cuda/raster/sh_basis.cuh"

namespace salientgs {
namespace cuda {
namespace {

__global__ void ShForwardKernel(int n, int num_coeffs, int degree, float3 cam_center,
                                const float* __restrict__ means,  // [N, 3]
                                const float* __restrict__ sh,     // [N, K, 3]
                                const int* __restrict__ radii,    // [N, 2]
                                float* __restrict__ colors) {     // [N, 3]
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  if (radii[2 * i] <= 0 || radii[2 * i + 1] <= 0) {
    colors[3 * i] = colors[3 * i + 1] = colors[3 * i + 2] = 0.f;
    return;
  }
  float3 d = make_float3(means[3 * i] - cam_center.x, means[3 * i + 1] - cam_center.y,
                         means[3 * i + 2] - cam_center.z);
  const float inv_norm = rsqrtf(fmaxf(Dot(d, d), 1e-30f));
  d = make_float3(d.x * inv_norm, d.y * inv_norm, d.z * inv_norm);
  float basis[kMaxShCoeffs];
  ShBasis(degree, d, basis);
  const int active = (degree + 1) * (degree + 1);
  const float* coeffs = sh + static_cast<long long>(i) * num_coeffs * 3;
  float rgb[3] = {0.5f, 0.5f, 0.5f};
  for (int k = 0; k < active; ++k) {
#pragma unroll
    for (int c = 0; c < 3; ++c) rgb[c] += basis[k] * coeffs[3 * k + c];
  }
#pragma unroll
  for (int c = 0; c < 3; ++c) colors[3 * i + c] = fmaxf(rgb[c], 0.f);
}

}  // namespace

void ShForward(const DeviceGaussians& g, const RasterCamera& camera, int degree, const int* radii, float* colors,
               cudaStream_t stream) {
  const int n = g.num_gaussians;
  if (n == 0) return;
  THROW_CHECK_MSG(degree >= 0 && (degree + 1) * (degree + 1) <= g.num_sh_coeffs,
                  "SH degree " << degree << " needs more coefficients than stored (" << g.num_sh_coeffs << ")");
  constexpr int kBlock = 256;
  ShForwardKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(n, g.num_sh_coeffs, degree,
                                                              CameraCenter(camera.viewmat), g.means, g.sh, radii,
                                                              colors);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
