// SPDX-License-Identifier: BSD-3-Clause
// Device math of one Gaussian, each function followed by its *_vjp twin (gsplat's Utils.cuh
// pattern). Derivations: docs/design/cuda_kernels.md; the CPU backend is the specification.
#pragma once

#include "cuda/common/mat.cuh"

namespace salientgs {
namespace cuda {

GS_HD float Sigmoid(float x) { return 1.f / (1.f + expf(-x)); }

// R(q^) for a unit quaternion (w, x, y, z).
GS_HD Mat3 QuatToRotmat(float4 q) {
  const float w = q.x, x = q.y, y = q.z, z = q.w;
  Mat3 r;
  r(0, 0) = 1.f - 2.f * (y * y + z * z);
  r(0, 1) = 2.f * (x * y - w * z);
  r(0, 2) = 2.f * (x * z + w * y);
  r(1, 0) = 2.f * (x * y + w * z);
  r(1, 1) = 1.f - 2.f * (x * x + z * z);
  r(1, 2) = 2.f * (y * z - w * x);
  r(2, 0) = 2.f * (x * z - w * y);
  r(2, 1) = 2.f * (y * z + w * x);
  r(2, 2) = 1.f - 2.f * (x * x + y * y);
  return r;
}
// Gradient wrt the unit quaternion (w, x, y, z) from G = dL/dR (row-major).
GS_HD float4 QuatToRotmatVjp(float4 q, const Mat3& g) {
  const float w = q.x, x = q.y, y = q.z, z = q.w;
  float4 v;
  v.x = 2.f * (x * (g(2, 1) - g(1, 2)) + y * (g(0, 2) - g(2, 0)) + z * (g(1, 0) - g(0, 1)));
  v.y = 2.f * (-2.f * x * (g(1, 1) + g(2, 2)) + y * (g(1, 0) + g(0, 1)) + z * (g(2, 0) + g(0, 2)) +
               w * (g(2, 1) - g(1, 2)));
  v.z = 2.f * (x * (g(1, 0) + g(0, 1)) - 2.f * y * (g(0, 0) + g(2, 2)) + z * (g(2, 1) + g(1, 2)) +
               w * (g(0, 2) - g(2, 0)));
  v.w = 2.f * (x * (g(2, 0) + g(0, 2)) + y * (g(2, 1) + g(1, 2)) - 2.f * z * (g(0, 0) + g(1, 1)) +
               w * (g(1, 0) - g(0, 1)));
  return v;
}

GS_HD float4 NormalizeQuat(float4 q, float* norm) {
  *norm = sqrtf(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  const float inv = 1.f / *norm;
  return make_float4(q.x * inv, q.y * inv, q.z * inv, q.w * inv);
}
// Gradient wrt the raw quaternion from the gradient wrt q^ = q / |q|.
GS_HD float4 NormalizeQuatVjp(float4 qn, float norm, float4 v_qn) {
  const float d = v_qn.x * qn.x + v_qn.y * qn.y + v_qn.z * qn.z + v_qn.w * qn.w;
  const float inv = 1.f / norm;
  return make_float4((v_qn.x - d * qn.x) * inv, (v_qn.y - d * qn.y) * inv, (v_qn.z - d * qn.z) * inv,
                     (v_qn.w - d * qn.w) * inv);
}

// Sigma = M M^T with M = R(q^) diag(exp(log_s)).
GS_HD Mat3 CovarianceFromQuatScale(float4 quat, float3 log_scale) {
  float norm;
  const Mat3 rot = QuatToRotmat(NormalizeQuat(quat, &norm));
  const float s[3] = {expf(log_scale.x), expf(log_scale.y), expf(log_scale.z)};
  Mat3 m;
#pragma unroll
  for (int i = 0; i < 3; ++i)
#pragma unroll
    for (int j = 0; j < 3; ++j) m(i, j) = rot(i, j) * s[j];
  return MulT(m, m);
}
// Adds dL/dquat (raw) and dL/dlog_scale given a symmetric dL/dSigma.
GS_HD void CovarianceFromQuatScaleVjp(float4 quat, float3 log_scale, const Mat3& v_sigma, float4* v_quat,
                                      float3* v_log_scale) {
  float norm;
  const float4 qn = NormalizeQuat(quat, &norm);
  const Mat3 rot = QuatToRotmat(qn);
  const float s[3] = {expf(log_scale.x), expf(log_scale.y), expf(log_scale.z)};
  Mat3 m;
#pragma unroll
  for (int i = 0; i < 3; ++i)
#pragma unroll
    for (int j = 0; j < 3; ++j) m(i, j) = rot(i, j) * s[j];
  // v_M = (v_Sigma + v_Sigma^T) M
  Mat3 sym;
#pragma unroll
  for (int k = 0; k < 9; ++k) sym.m[k] = v_sigma.m[k] + v_sigma.m[3 * (k % 3) + k / 3];
  const Mat3 v_m = Mul(sym, m);
  Mat3 v_rot;
  float v_s[3] = {0.f, 0.f, 0.f};
#pragma unroll
  for (int i = 0; i < 3; ++i)
#pragma unroll
    for (int j = 0; j < 3; ++j) {
      v_rot(i, j) = v_m(i, j) * s[j];
      v_s[j] += rot(i, j) * v_m(i, j);
    }
  const float4 v_qn = QuatToRotmatVjp(qn, v_rot);
  const float4 v_q = NormalizeQuatVjp(qn, norm, v_qn);
  v_quat->x += v_q.x;
  v_quat->y += v_q.y;
  v_quat->z += v_q.z;
  v_quat->w += v_q.w;
  v_log_scale->x += v_s[0] * s[0];
  v_log_scale->y += v_s[1] * s[1];
  v_log_scale->z += v_s[2] * s[2];
}

}  // namespace cuda
}  // namespace salientgs
