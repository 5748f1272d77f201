// CPU reference of the BA term of joint pose refinement (issue 6): the mean
// reprojection distance of the view's fixed SfM observations through its
// current pose, and its gradient w.r.t. the view matrix and the intrinsics
// (added to the photometric one, so the camera update sees both). The GPU twin is
// cuda/loss/reprojection_loss.cu.
//   x_c = R X + t,  u = fx x/z + cx,  v = fy y/z + cy,
//   d_j = sqrt((u - x_j)^2 + (v - y_j)^2 + eps^2)   (smooth at d = 0)
//   L   = weight * sum_j d_j / M                      (M = all observations;
//                                                      points with z <= near add 0)
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "gs_trainer/render/backend.h"
#include "gs_trainer/render/cpu/types.h"

namespace salientgs {
namespace cpu {

// Returns sum_j d_j / M (pixels); adds weight * dL/d(camera) into v_camera
// (view matrix and intrinsics).
template <typename T>
double ReprojectionLoss(const CameraT<T>& cam, const std::vector<ReprojectionObservation>& obs, T weight,
                        CameraGrad<T>* v_camera) {
  if (obs.empty()) return 0.0;
  const T inv_m = T(1) / T(obs.size());
  const T eps2 = T(kReprojectionEpsilon) * T(kReprojectionEpsilon);
  double sum = 0;
  for (const ReprojectionObservation& o : obs) {
    const Eigen::Matrix<T, 3, 1> X(T(o.X), T(o.Y), T(o.Z));
    const Eigen::Matrix<T, 3, 1> p = cam.R * X + cam.t;
    if (p.z() <= cam.near_plane) continue;
    const T iz = T(1) / p.z();
    const T ru = cam.fx * p.x() * iz + cam.cx - T(o.x);
    const T rv = cam.fy * p.y() * iz + cam.cy - T(o.y);
    const T d = std::sqrt(ru * ru + rv * rv + eps2);
    sum += static_cast<double>(d);
    const T gu = weight * inv_m * ru / d, gv = weight * inv_m * rv / d;
    const T gp[3] = {gu * cam.fx * iz, gv * cam.fy * iz, -(gu * cam.fx * p.x() + gv * cam.fy * p.y()) * iz * iz};
    const T xh[4] = {X.x(), X.y(), X.z(), T(1)};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) v_camera->viewmat[r * 4 + c] += gp[r] * xh[c];
    v_camera->intrinsics[0] += gu * p.x() * iz;
    v_camera->intrinsics[1] += gv * p.y() * iz;
    v_camera->intrinsics[2] += gu;
    v_camera->intrinsics[3] += gv;
  }
  return sum / static_cast<double>(obs.size());
}

}  // namespace cpu
}  // namespace salientgs
