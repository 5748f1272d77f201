// SPDX-License-Identifier: BSD-3-Clause
// Fused EWA projection backward: one thread per Gaussian, recomputing the forward quantities
// (design doc section 5.2), plus the per-view camera gradient (view matrix, section 5.3, and
// the intrinsics) reduced per warp and added with one atomic per entry and warp.
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/projection.h"
#include "cuda/raster/projection_math.cuh"

namespace salientgs {
namespace cuda {
namespace {

__global__ void ProjectionBackwardKernel(int n, RasterCamera cam,
                                         const float* __restrict__ means,           // [N, 3]
                                         const float* __restrict__ quats,           // [N, 4]
                                         const float* __restrict__ log_scales,      // [N, 3]
                                         const float* __restrict__ opacity_logits,  // [N]
                                         const int* __restrict__ radii,             // [N, 2]
                                         const float* __restrict__ v_means2d,       // [N, 2] or null
                                         const float* __restrict__ v_depths,        // [N] or null
                                         const float* __restrict__ v_conics,        // [N, 3] or null
                                         const float* __restrict__ v_opacities,     // [N] or null
                                         float* __restrict__ v_means,               // [N, 3] added
                                         float* __restrict__ v_quats,               // [N, 4] added
                                         float* __restrict__ v_log_scales,          // [N, 3] added
                                         float* __restrict__ v_opacity_logits,      // [N] added
                                         float* __restrict__ v_camera) {            // [20] added, or null
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  // No early return before the warp reduction: every lane takes part.
  const bool active = i < n && radii[2 * i] > 0 && radii[2 * i + 1] > 0;
  float v_view[12];
#pragma unroll
  for (int k = 0; k < 12; ++k) v_view[k] = 0.f;
  float v_k[4] = {0.f, 0.f, 0.f, 0.f};  // fx, fy, cx, cy

  if (active) {
    const Mat3 rv = ViewRotation(cam.viewmat);
    const float3 tv = ViewTranslation(cam.viewmat);
    const float3 mu = make_float3(means[3 * i], means[3 * i + 1], means[3 * i + 2]);
    float3 p = Mul(rv, mu);
    p.x += tv.x;
    p.y += tv.y;
    p.z += tv.z;
    const float4 q = make_float4(quats[4 * i], quats[4 * i + 1], quats[4 * i + 2], quats[4 * i + 3]);
    const float3 ls = make_float3(log_scales[3 * i], log_scales[3 * i + 1], log_scales[3 * i + 2]);
    const Mat3 sigma = CovarianceFromQuatScale(q, ls);
    const Mat3 rs = Mul(rv, sigma);
    const Mat3 sigma_cam = MulT(rs, rv);
    const PerspectiveJacobian jac = ComputeJacobian(cam, p);
    float3 cov2d = ProjectCovariance(jac, sigma_cam);
    cov2d.x += kEps2d;
    cov2d.z += kEps2d;
    const float inv_det = 1.f / (cov2d.x * cov2d.z - cov2d.y * cov2d.y);
    const float ca = cov2d.z * inv_det, cb = -cov2d.y * inv_det, cc = cov2d.x * inv_det;

    // 1. conic -> dilated 2D covariance: v_S = -K V K with V = [[va, vb/2], [vb/2, vc]].
    float g00 = 0.f, g01 = 0.f, g11 = 0.f;
    if (v_conics != nullptr) {
      const float va = v_conics[3 * i], vb = 0.5f * v_conics[3 * i + 1], vc = v_conics[3 * i + 2];
      // K V
      const float kv00 = ca * va + cb * vb, kv01 = ca * vb + cb * vc;
      const float kv10 = cb * va + cc * vb, kv11 = cb * vb + cc * vc;
      g00 = -(kv00 * ca + kv01 * cb);
      g01 = -(kv00 * cb + kv01 * cc);
      g11 = -(kv10 * cb + kv11 * cc);
    }
    // 2. Sigma2d = J Sigma_c J^T: v_Sigma_c = J^T G J, v_J = 2 G J Sigma_c.
    const float jm[2][3] = {{jac.j00, 0.f, jac.j02}, {0.f, jac.j11, jac.j12}};
    const float gm[2][2] = {{g00, g01}, {g01, g11}};
    float gj[2][3];  // G J
#pragma unroll
    for (int r = 0; r < 2; ++r)
#pragma unroll
      for (int c = 0; c < 3; ++c) gj[r][c] = gm[r][0] * jm[0][c] + gm[r][1] * jm[1][c];
    Mat3 v_sigma_cam;
#pragma unroll
    for (int r = 0; r < 3; ++r)
#pragma unroll
      for (int c = 0; c < 3; ++c) v_sigma_cam(r, c) = jm[0][r] * gj[0][c] + jm[1][r] * gj[1][c];
    float v_j[2][3];
#pragma unroll
    for (int r = 0; r < 2; ++r)
#pragma unroll
      for (int c = 0; c < 3; ++c)
        v_j[r][c] = 2.f * (gj[r][0] * sigma_cam(0, c) + gj[r][1] * sigma_cam(1, c) + gj[r][2] * sigma_cam(2, c));

    // 3. Camera-space point: mean2d, J and depth.
    const float rz = 1.f / p.z, rz2 = rz * rz, rz3 = rz2 * rz;
    float3 v_p = make_float3(0.f, 0.f, 0.f);
    if (v_means2d != nullptr) {
      const float vu = v_means2d[2 * i], vv = v_means2d[2 * i + 1];
      v_p.x += cam.fx * rz * vu;
      v_p.y += cam.fy * rz * vv;
      v_p.z -= (cam.fx * p.x * vu + cam.fy * p.y * vv) * rz2;
      v_k[0] += vu * p.x * rz;
      v_k[1] += vv * p.y * rz;
      v_k[2] += vu;
      v_k[3] += vv;
    }
    // J's rows are proportional to fx and fy, except a clamped j02 (j12): fx tx is then
    // z (W - cx + m W/2) or -z (cx + m W/2), independent of fx, with d/dcx = 1/z.
    v_k[0] += v_j[0][0] * jac.j00 / cam.fx;
    v_k[1] += v_j[1][1] * jac.j11 / cam.fy;
    if (jac.clamped_x) {
      v_k[2] += v_j[0][2] * rz;
    } else {
      v_k[0] += v_j[0][2] * jac.j02 / cam.fx;
    }
    if (jac.clamped_y) {
      v_k[3] += v_j[1][2] * rz;
    } else {
      v_k[1] += v_j[1][2] * jac.j12 / cam.fy;
    }
    if (v_depths != nullptr) v_p.z += v_depths[i];
    v_p.z += -cam.fx * rz2 * v_j[0][0] - cam.fy * rz2 * v_j[1][1];
    if (jac.clamped_x) {
      v_p.z += cam.fx * jac.tx * rz3 * v_j[0][2];
    } else {
      v_p.x += -cam.fx * rz2 * v_j[0][2];
      v_p.z += 2.f * cam.fx * jac.tx * rz3 * v_j[0][2];
    }
    if (jac.clamped_y) {
      v_p.z += cam.fy * jac.ty * rz3 * v_j[1][2];
    } else {
      v_p.y += -cam.fy * rz2 * v_j[1][2];
      v_p.z += 2.f * cam.fy * jac.ty * rz3 * v_j[1][2];
    }

    // 4. World -> camera: v_mu = R^T v_p, v_Sigma = R^T v_Sigma_c R.
    const float3 v_mu = TMul(rv, v_p);
    v_means[3 * i] += v_mu.x;
    v_means[3 * i + 1] += v_mu.y;
    v_means[3 * i + 2] += v_mu.z;
    const Mat3 v_sigma = Mul(TMul(rv, v_sigma_cam), rv);
    float4 v_q = make_float4(0.f, 0.f, 0.f, 0.f);
    float3 v_ls = make_float3(0.f, 0.f, 0.f);
    CovarianceFromQuatScaleVjp(q, ls, v_sigma, &v_q, &v_ls);
    v_quats[4 * i] += v_q.x;
    v_quats[4 * i + 1] += v_q.y;
    v_quats[4 * i + 2] += v_q.z;
    v_quats[4 * i + 3] += v_q.w;
    v_log_scales[3 * i] += v_ls.x;
    v_log_scales[3 * i + 1] += v_ls.y;
    v_log_scales[3 * i + 2] += v_ls.z;
    if (v_opacities != nullptr) {
      const float o = Sigmoid(opacity_logits[i]);
      v_opacity_logits[i] += v_opacities[i] * o * (1.f - o);
    }

    // 5. View matrix: v_R = v_p mu^T + 2 v_Sigma_c R Sigma (both symmetric), v_t = v_p.
    if (v_camera != nullptr) {
      const Mat3 vsr = Mul(v_sigma_cam, rs);  // v_Sigma_c R Sigma
      const float vp[3] = {v_p.x, v_p.y, v_p.z};
      const float m[3] = {mu.x, mu.y, mu.z};
#pragma unroll
      for (int r = 0; r < 3; ++r) {
#pragma unroll
        for (int c = 0; c < 3; ++c) v_view[4 * r + c] = vp[r] * m[c] + 2.f * vsr(r, c);
        v_view[4 * r + 3] = vp[r];
      }
    }
  }
  if (v_camera != nullptr) {
    WarpSumAtomicAdd<12>(v_view, v_camera);
    WarpSumAtomicAdd<4>(v_k, v_camera + kViewMatrixGradientSize);
  }
}

}  // namespace

void ProjectionBackward(const DeviceGaussians& g, const RasterCamera& camera, const int* radii,
                        const ProjectedGradients& v_in, const DeviceGaussianGrads& grads, float* v_camera,
                        cudaStream_t stream) {
  const int n = g.num_gaussians;
  if (n == 0) return;
  constexpr int kBlock = 256;
  ProjectionBackwardKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(
      n, camera, g.means, g.quats, g.log_scales, g.opacity_logits, radii, v_in.v_means2d, v_in.v_depths,
      v_in.v_conics, v_in.v_opacities, grads.v_means, grads.v_quats, grads.v_log_scales, grads.v_opacity_logits,
      v_camera);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
