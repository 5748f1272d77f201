// SPDX-License-Identifier: BSD-3-Clause
// Real SH basis in 3DGS storage order (design doc section 6 table) and its gradient wrt the
// unit direction. Polynomial form, identical to Sloan's factorisation for |d| = 1.
#pragma once

#include "cuda/common/mat.cuh"

namespace salientgs {
namespace cuda {

constexpr float kShC0 = 0.28209479177387814f;
constexpr float kShC1 = 0.4886025119029199f;
// Scalars rather than arrays: namespace-scope constexpr arrays are not usable in device code.
constexpr float kShC2_0 = 1.0925484305920792f, kShC2_1 = -1.0925484305920792f, kShC2_2 = 0.31539156525252005f,
                kShC2_3 = -1.0925484305920792f, kShC2_4 = 0.5462742152960396f;
constexpr float kShC3_0 = -0.5900435899266435f, kShC3_1 = 2.890611442640554f, kShC3_2 = -0.4570457994644658f,
                kShC3_3 = 0.3731763325901154f, kShC3_4 = -0.4570457994644658f, kShC3_5 = 1.445305721320277f,
                kShC3_6 = -0.5900435899266435f;

// basis[k] for k < (degree+1)^2.
__device__ __forceinline__ void ShBasis(int degree, float3 d, float* basis /*[16]*/) {
  const float x = d.x, y = d.y, z = d.z;
  basis[0] = kShC0;
  if (degree < 1) return;
  basis[1] = -kShC1 * y;
  basis[2] = kShC1 * z;
  basis[3] = -kShC1 * x;
  if (degree < 2) return;
  const float xx = x * x, yy = y * y, zz = z * z;
  basis[4] = kShC2_0 * x * y;
  basis[5] = kShC2_1 * y * z;
  basis[6] = kShC2_2 * (2.f * zz - xx - yy);
  basis[7] = kShC2_3 * x * z;
  basis[8] = kShC2_4 * (xx - yy);
  if (degree < 3) return;
  basis[9] = kShC3_0 * y * (3.f * xx - yy);
  basis[10] = kShC3_1 * x * y * z;
  basis[11] = kShC3_2 * y * (4.f * zz - xx - yy);
  basis[12] = kShC3_3 * z * (2.f * zz - 3.f * xx - 3.f * yy);
  basis[13] = kShC3_4 * x * (4.f * zz - xx - yy);
  basis[14] = kShC3_5 * z * (xx - yy);
  basis[15] = kShC3_6 * x * (xx - 3.f * yy);
}

// sum_k w[k] dY_k/dd for k < (degree+1)^2 (w[k] = dL/dY_k).
__device__ __forceinline__ float3 ShBasisVjp(int degree, float3 d, const float* w /*[16]*/) {
  const float x = d.x, y = d.y, z = d.z;
  float3 g = make_float3(0.f, 0.f, 0.f);
  if (degree < 1) return g;
  g.y += -kShC1 * w[1];
  g.z += kShC1 * w[2];
  g.x += -kShC1 * w[3];
  if (degree < 2) return g;
  const float xx = x * x, yy = y * y, zz = z * z;
  g.x += kShC2_0 * y * w[4];
  g.y += kShC2_0 * x * w[4];
  g.y += kShC2_1 * z * w[5];
  g.z += kShC2_1 * y * w[5];
  g.x += kShC2_2 * -2.f * x * w[6];
  g.y += kShC2_2 * -2.f * y * w[6];
  g.z += kShC2_2 * 4.f * z * w[6];
  g.x += kShC2_3 * z * w[7];
  g.z += kShC2_3 * x * w[7];
  g.x += kShC2_4 * 2.f * x * w[8];
  g.y += kShC2_4 * -2.f * y * w[8];
  if (degree < 3) return g;
  g.x += kShC3_0 * 6.f * x * y * w[9];
  g.y += kShC3_0 * (3.f * xx - 3.f * yy) * w[9];
  g.x += kShC3_1 * y * z * w[10];
  g.y += kShC3_1 * x * z * w[10];
  g.z += kShC3_1 * x * y * w[10];
  g.x += kShC3_2 * -2.f * x * y * w[11];
  g.y += kShC3_2 * (4.f * zz - xx - 3.f * yy) * w[11];
  g.z += kShC3_2 * 8.f * y * z * w[11];
  g.x += kShC3_3 * -6.f * x * z * w[12];
  g.y += kShC3_3 * -6.f * y * z * w[12];
  g.z += kShC3_3 * (6.f * zz - 3.f * xx - 3.f * yy) * w[12];
  g.x += kShC3_4 * (4.f * zz - 3.f * xx - yy) * w[13];
  g.y += kShC3_4 * -2.f * x * y * w[13];
  g.z += kShC3_4 * 8.f * x * z * w[13];
  g.x += kShC3_5 * 2.f * x * z * w[14];
  g.y += kShC3_5 * -2.f * y * z * w[14];
  g.z += kShC3_5 * (xx - yy) * w[14];
  g.x += kShC3_6 * (3.f * xx - 3.f * yy) * w[15];
  g.y += kShC3_6 * -6.f * x * y * w[15];
  return g;
}

}  // namespace cuda
}  // namespace salientgs
