// SPDX-License-Identifier: BSD-3-Clause
// Shared device helpers of projection_fwd.cu and projection_bwd.cu: the clamped perspective
// Jacobian and the 2D covariance, recomputed identically by both passes.
#pragma once

#include "cuda/common/gaussian_math.cuh"
#include "cuda/include/gs_cuda/raster_config.h"
#include "cuda/include/gs_cuda/raster_types.h"

namespace salientgs {
namespace cuda {

// 2x3 Jacobian of the pinhole projection at camera point p, evaluated with x/z and y/z clamped to
// the FoV band widened by kFovClampMargin (gsplat's asymmetric limits; the mean itself is not clamped).
struct PerspectiveJacobian {
  float j00, j02, j11, j12;  // J = [[j00, 0, j02], [0, j11, j12]]
  float tx, ty;              // the clamped x, y used inside J
  bool clamped_x, clamped_y;
};

GS_HD PerspectiveJacobian ComputeJacobian(const RasterCamera& cam, float3 p) {
  const float tan_fx = 0.5f * cam.width / cam.fx;
  const float tan_fy = 0.5f * cam.height / cam.fy;
  const float lim_x_pos = (cam.width - cam.cx) / cam.fx + kFovClampMargin * tan_fx;
  const float lim_x_neg = cam.cx / cam.fx + kFovClampMargin * tan_fx;
  const float lim_y_pos = (cam.height - cam.cy) / cam.fy + kFovClampMargin * tan_fy;
  const float lim_y_neg = cam.cy / cam.fy + kFovClampMargin * tan_fy;
  const float rz = 1.f / p.z;
  const float xz = p.x * rz, yz = p.y * rz;
  PerspectiveJacobian j;
  j.clamped_x = xz < -lim_x_neg || xz > lim_x_pos;
  j.clamped_y = yz < -lim_y_neg || yz > lim_y_pos;
  j.tx = p.z * fminf(lim_x_pos, fmaxf(-lim_x_neg, xz));
  j.ty = p.z * fminf(lim_y_pos, fmaxf(-lim_y_neg, yz));
  j.j00 = cam.fx * rz;
  j.j11 = cam.fy * rz;
  j.j02 = -cam.fx * j.tx * rz * rz;
  j.j12 = -cam.fy * j.ty * rz * rz;
  return j;
}

// Sigma2d = J Sigma_c J^T as (xx, xy, yy), before dilation.
GS_HD float3 ProjectCovariance(const PerspectiveJacobian& j, const Mat3& sc) {
  // rows of J Sigma_c
  const float r00 = j.j00 * sc(0, 0) + j.j02 * sc(2, 0);
  const float r01 = j.j00 * sc(0, 1) + j.j02 * sc(2, 1);
  const float r02 = j.j00 * sc(0, 2) + j.j02 * sc(2, 2);
  const float r11 = j.j11 * sc(1, 1) + j.j12 * sc(2, 1);
  const float r12 = j.j11 * sc(1, 2) + j.j12 * sc(2, 2);
  return make_float3(r00 * j.j00 + r02 * j.j02, r01 * j.j11 + r02 * j.j12, r11 * j.j11 + r12 * j.j12);
}

}  // namespace cuda
}  // namespace salientgs
