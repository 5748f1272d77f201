// SPDX-License-Identifier: BSD-3-Clause
// Fused EWA projection forward: one thread per Gaussian (design doc section 2).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/projection.h"
#include "cuda/raster/projection_math.cuh"

namespace salientgs {
namespace cuda {
namespace {

// Projects Gaussian i; returns whether it is visible (radii > 0).
__device__ __forceinline__ bool ProjectOne(int i, const RasterCamera& cam,
                                           const float* __restrict__ means,           // [N, 3]
                                           const float* __restrict__ quats,           // [N, 4]
                                           const float* __restrict__ log_scales,      // [N, 3]
                                           const float* __restrict__ opacity_logits,  // [N]
                                           int* __restrict__ radii,                   // [N, 2]
                                           float* __restrict__ means2d,               // [N, 2]
                                           float* __restrict__ depths,                // [N]
                                           float* __restrict__ conics,                // [N, 3]
                                           float* __restrict__ opacities) {           // [N]
  radii[2 * i] = 0;
  radii[2 * i + 1] = 0;
  const Mat3 rv = ViewRotation(cam.viewmat);
  const float3 tv = ViewTranslation(cam.viewmat);
  const float3 mu = make_float3(means[3 * i], means[3 * i + 1], means[3 * i + 2]);
  float3 p = Mul(rv, mu);
  p.x += tv.x;
  p.y += tv.y;
  p.z += tv.z;
  depths[i] = p.z;
  const float opacity = Sigmoid(opacity_logits[i]);
  opacities[i] = opacity;
  if (!(p.z >= cam.near_plane && p.z <= cam.far_plane)) return false;
  // Below 1/255 nothing of this Gaussian would be composited; also keeps the extent real.
  if (opacity < kAlphaMin) return false;

  const float4 q = make_float4(quats[4 * i], quats[4 * i + 1], quats[4 * i + 2], quats[4 * i + 3]);
  const float3 ls = make_float3(log_scales[3 * i], log_scales[3 * i + 1], log_scales[3 * i + 2]);
  const Mat3 sigma = CovarianceFromQuatScale(q, ls);
  const Mat3 sigma_cam = MulT(Mul(rv, sigma), rv);
  const PerspectiveJacobian jac = ComputeJacobian(cam, p);
  float3 cov2d = ProjectCovariance(jac, sigma_cam);
  cov2d.x += kEps2d;
  cov2d.z += kEps2d;
  const float det = cov2d.x * cov2d.z - cov2d.y * cov2d.y;
  if (!(det > 0.f)) return false;
  const float inv_det = 1.f / det;

  // Opacity-aware extent: alpha = o exp(-e^2 / 2) reaches 1/255 at e = sqrt(2 ln(255 o)).
  const float extent = fminf(kMaxExtentSigma, sqrtf(2.f * logf(opacity / kAlphaMin)));
  const float rx = ceilf(extent * sqrtf(cov2d.x));
  const float ry = ceilf(extent * sqrtf(cov2d.z));
  const float u = cam.fx * p.x / p.z + cam.cx;
  const float v = cam.fy * p.y / p.z + cam.cy;
  if (!(rx > 0.f && ry > 0.f)) return false;
  if (u + rx <= 0.f || u - rx >= cam.width || v + ry <= 0.f || v - ry >= cam.height) return false;

  radii[2 * i] = static_cast<int>(rx);
  radii[2 * i + 1] = static_cast<int>(ry);
  means2d[2 * i] = u;
  means2d[2 * i + 1] = v;
  conics[3 * i] = cov2d.z * inv_det;
  conics[3 * i + 1] = -cov2d.y * inv_det;
  conics[3 * i + 2] = cov2d.x * inv_det;
  return true;
}

__global__ void ProjectionForwardKernel(int n, RasterCamera cam,
                                        const float* __restrict__ means,           // [N, 3]
                                        const float* __restrict__ quats,           // [N, 4]
                                        const float* __restrict__ log_scales,      // [N, 3]
                                        const float* __restrict__ opacity_logits,  // [N]
                                        int* __restrict__ radii,                   // [N, 2]
                                        float* __restrict__ means2d,               // [N, 2]
                                        float* __restrict__ depths,                // [N]
                                        float* __restrict__ conics,                // [N, 3]
                                        float* __restrict__ opacities,             // [N]
                                        int* __restrict__ num_visible) {           // [1] or null
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  const bool visible = i < n && ProjectOne(i, cam, means, quats, log_scales, opacity_logits, radii, means2d,
                                           depths, conics, opacities);
  if (num_visible != nullptr) {
    const int block_count = __syncthreads_count(visible);
    if (threadIdx.x == 0 && block_count > 0) atomicAdd(num_visible, block_count);
  }
}

}  // namespace

void ProjectionForward(const DeviceGaussians& g, const RasterCamera& camera, const ProjectedGaussians& out,
                       cudaStream_t stream) {
  const int n = g.num_gaussians;
  if (n == 0) return;
  constexpr int kBlock = 256;
  ProjectionForwardKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(n, camera, g.means, g.quats, g.log_scales,
                                                                      g.opacity_logits, out.radii, out.means2d,
                                                                      out.depths, out.conics, out.opacities,
                                                                      out.num_visible);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
