// SPDX-License-Identifier: BSD-3-Clause
// EWA projection of 3D Gaussians into one view (design doc sections 2 and 5.2/5.3).
// Launchers only: raw device pointers, sizes and a stream. Compiles without nvcc.
#pragma once

#include <cuda_runtime_api.h>

#include "cuda/include/gs_cuda/raster_types.h"

namespace salientgs {
namespace cuda {

// Per-Gaussian screen-space state produced by the forward pass (all device pointers).
struct ProjectedGaussians {
  int* radii = nullptr;        // [N, 2] per-axis screen radius in px; (0, 0) = culled
  float* means2d = nullptr;    // [N, 2] pixel position of the projected mean
  float* depths = nullptr;     // [N]    camera z
  float* conics = nullptr;     // [N, 3] inverse dilated 2D covariance (a, b, c): [[a, b], [b, c]]
  float* opacities = nullptr;  // [N]    sigmoid(opacity_logit)
  int* num_visible = nullptr;  // [1]    optional: += number of Gaussians with radii > 0
};

// Fused projection: world->camera, covariance from (quat, log_scale), clamped-FoV Jacobian,
// 0.3 px^2 dilation, inverse, opacity-aware per-axis radii, near/far and image-bounds culls.
void ProjectionForward(const DeviceGaussians& gaussians, const RasterCamera& camera,
                       const ProjectedGaussians& out, cudaStream_t stream);

// Gradients flowing into the projection outputs (device pointers, any may be null = zero).
struct ProjectedGradients {
  const float* v_means2d = nullptr;    // [N, 2]
  const float* v_depths = nullptr;     // [N]
  const float* v_conics = nullptr;     // [N, 3] wrt (a, b, c) as stored
  const float* v_opacities = nullptr;  // [N]    wrt the activated opacity
};

// Back-propagates into grads.v_means, v_quats, v_log_scales, v_opacity_logits (added) and, when
// v_camera != nullptr, into the camera gradient (kCameraGradientSize floats, added: the 4x4
// row-major view matrix with row 3 untouched, then fx, fy, cx, cy), reduced per warp before
// one atomic per entry (gsplat's fused projection backward).
void ProjectionBackward(const DeviceGaussians& gaussians, const RasterCamera& camera,
                        const int* radii /*[N, 2]*/, const ProjectedGradients& v_in,
                        const DeviceGaussianGrads& grads, float* v_camera /*[20] or null*/,
                        cudaStream_t stream);

}  // namespace cuda
}  // namespace salientgs
