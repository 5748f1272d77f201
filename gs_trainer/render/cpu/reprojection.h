// CPU reference of the BA term of joint pose refinement: the mean penalty of
// the view's SfM observations through its current camera, and its gradient
// w.r.t. the view matrix, the intrinsics and (free track points) the points.
// The GPU twin is cuda/loss/reprojection_loss.cu.
//   x_c = R X + t,  u = fx x/z + cx,  v = fy y/z + cy,  r = (u - x_j, v - y_j)
//   kL2:    rho = sqrt(|r|^2 + eps^2)               (smooth at r = 0)
//   kHuber: rho = h(r_u) + h(r_v), h the Huber function of width delta
//   L = weight * sum_j rho_j / M   (M = all observations; points with z <= near add 0)
// The returned statistic is the mean Euclidean distance |r| (pixels), whatever rho.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "gs_trainer/render/backend.h"
#include "gs_trainer/render/cpu/types.h"

namespace salientgs {
namespace cpu {

// d rho / d r of the penalty (2 components).
template <typename T>
void ReprojectionPenaltyGradient(ReprojectionLossType type, T delta, T ru, T rv, T* gu, T* gv) {
  if (type == ReprojectionLossType::kHuber) {
    auto h = [delta](T s) { return std::abs(s) <= delta ? s : (s > T(0) ? delta : -delta); };
    *gu = h(ru);
    *gv = h(rv);
    return;
  }
  const T eps2 = T(kReprojectionEpsilon) * T(kReprojectionEpsilon);
  const T d = std::sqrt(ru * ru + rv * rv + eps2);
  *gu = ru / d;
  *gv = rv / d;
}

template <typename T>
T ReprojectionPenalty(ReprojectionLossType type, T delta, T ru, T rv) {
  if (type == ReprojectionLossType::kHuber) {
    auto h = [delta](T s) { return std::abs(s) <= delta ? T(0.5) * s * s : delta * (std::abs(s) - T(0.5) * delta); };
    return h(ru) + h(rv);
  }
  const T eps2 = T(kReprojectionEpsilon) * T(kReprojectionEpsilon);
  return std::sqrt(ru * ru + rv * rv + eps2);
}

struct ReprojectionResult {
  double mean_distance = 0;  // mean |r| over all observations (pixels)
  double mean_penalty = 0;   // mean rho (the term before its weight)
};

// Adds weight * dL/d(camera) into v_camera (view matrix and intrinsics) and,
// when v_points is set, weight * dL/dX into v_points [P*3]. `points` [P*3].
template <typename T>
ReprojectionResult ReprojectionLoss(const CameraT<T>& cam, const std::vector<ReprojectionObservation>& obs,
                                    const std::vector<T>& points, T weight, ReprojectionLossType type, T delta,
                                    CameraGrad<T>* v_camera, std::vector<T>* v_points) {
  ReprojectionResult result;
  if (obs.empty()) return result;
  const T inv_m = T(1) / T(obs.size());
  double sum_distance = 0, sum_penalty = 0;
  for (const ReprojectionObservation& o : obs) {
    const T* P = &points[3 * static_cast<size_t>(o.point)];
    const Eigen::Matrix<T, 3, 1> X(P[0], P[1], P[2]);
    const Eigen::Matrix<T, 3, 1> p = cam.R * X + cam.t;
    if (p.z() <= cam.near_plane) continue;
    const T iz = T(1) / p.z();
    const T ru = cam.fx * p.x() * iz + cam.cx - T(o.x);
    const T rv = cam.fy * p.y() * iz + cam.cy - T(o.y);
    sum_distance += std::sqrt(static_cast<double>(ru * ru + rv * rv));
    sum_penalty += static_cast<double>(ReprojectionPenalty(type, delta, ru, rv));
    T du, dv;
    ReprojectionPenaltyGradient(type, delta, ru, rv, &du, &dv);
    const T gu = weight * inv_m * du, gv = weight * inv_m * dv;
    // dL/dp of the camera-space point.
    const T gp[3] = {gu * cam.fx * iz, gv * cam.fy * iz, -(gu * cam.fx * p.x() + gv * cam.fy * p.y()) * iz * iz};
    const T xh[4] = {X.x(), X.y(), X.z(), T(1)};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) v_camera->viewmat[r * 4 + c] += gp[r] * xh[c];
    v_camera->intrinsics[0] += gu * p.x() * iz;
    v_camera->intrinsics[1] += gv * p.y() * iz;
    v_camera->intrinsics[2] += gu;
    v_camera->intrinsics[3] += gv;
    if (v_points != nullptr) {
      T* g = &(*v_points)[3 * static_cast<size_t>(o.point)];
      for (int c = 0; c < 3; ++c) g[c] += cam.R(0, c) * gp[0] + cam.R(1, c) * gp[1] + cam.R(2, c) * gp[2];
    }
  }
  result.mean_distance = sum_distance / static_cast<double>(obs.size());
  result.mean_penalty = sum_penalty / static_cast<double>(obs.size());
  return result;
}

}  // namespace cpu
}  // namespace salientgs
