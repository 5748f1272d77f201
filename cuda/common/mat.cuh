// SPDX-License-Identifier: BSD-3-Clause
// Tiny row-major 3x3 / 2x2 matrix helpers for device code (no glm: gsplat's glm is
// column-major and that is where index bugs come from).
#pragma once

#include <cuda_runtime.h>

namespace salientgs {
namespace cuda {

#define GS_HD __host__ __device__ __forceinline__

struct Mat3 {
  float m[9];  // row-major: m[3 * i + j] = M[i][j]
  GS_HD float& operator()(int i, int j) { return m[3 * i + j]; }
  GS_HD float operator()(int i, int j) const { return m[3 * i + j]; }
};

GS_HD Mat3 Zero3() {
  Mat3 r;
#pragma unroll
  for (int k = 0; k < 9; ++k) r.m[k] = 0.f;
  return r;
}
GS_HD Mat3 Mul(const Mat3& a, const Mat3& b) {
  Mat3 r;
#pragma unroll
  for (int i = 0; i < 3; ++i)
#pragma unroll
    for (int j = 0; j < 3; ++j) r(i, j) = a(i, 0) * b(0, j) + a(i, 1) * b(1, j) + a(i, 2) * b(2, j);
  return r;
}
// a * b^T
GS_HD Mat3 MulT(const Mat3& a, const Mat3& b) {
  Mat3 r;
#pragma unroll
  for (int i = 0; i < 3; ++i)
#pragma unroll
    for (int j = 0; j < 3; ++j) r(i, j) = a(i, 0) * b(j, 0) + a(i, 1) * b(j, 1) + a(i, 2) * b(j, 2);
  return r;
}
// a^T * b
GS_HD Mat3 TMul(const Mat3& a, const Mat3& b) {
  Mat3 r;
#pragma unroll
  for (int i = 0; i < 3; ++i)
#pragma unroll
    for (int j = 0; j < 3; ++j) r(i, j) = a(0, i) * b(0, j) + a(1, i) * b(1, j) + a(2, i) * b(2, j);
  return r;
}
GS_HD float3 Mul(const Mat3& a, float3 v) {
  return make_float3(a(0, 0) * v.x + a(0, 1) * v.y + a(0, 2) * v.z, a(1, 0) * v.x + a(1, 1) * v.y + a(1, 2) * v.z,
                     a(2, 0) * v.x + a(2, 1) * v.y + a(2, 2) * v.z);
}
// a^T * v
GS_HD float3 TMul(const Mat3& a, float3 v) {
  return make_float3(a(0, 0) * v.x + a(1, 0) * v.y + a(2, 0) * v.z, a(0, 1) * v.x + a(1, 1) * v.y + a(2, 1) * v.z,
                     a(0, 2) * v.x + a(1, 2) * v.y + a(2, 2) * v.z);
}
GS_HD float Dot(float3 a, float3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Rotation part of a row-major [3, 4] cam_from_world.
GS_HD Mat3 ViewRotation(const float* viewmat) {
  Mat3 r;
#pragma unroll
  for (int i = 0; i < 3; ++i)
#pragma unroll
    for (int j = 0; j < 3; ++j) r(i, j) = viewmat[4 * i + j];
  return r;
}
GS_HD float3 ViewTranslation(const float* viewmat) { return make_float3(viewmat[3], viewmat[7], viewmat[11]); }
// Camera centre in world coordinates: c = -R^T t.
GS_HD float3 CameraCenter(const float* viewmat) {
  const float3 t = ViewTranslation(viewmat);
  const float3 c = TMul(ViewRotation(viewmat), t);
  return make_float3(-c.x, -c.y, -c.z);
}

}  // namespace cuda
}  // namespace salientgs
