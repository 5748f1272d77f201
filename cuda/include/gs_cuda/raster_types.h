// SPDX-License-Identifier: BSD-3-Clause
// Plain-old-data inputs of the raster kernels, shared by host launchers and device code.
// Compiles without nvcc.
#pragma once

#include <cstdint>

namespace salientgs {
namespace cuda {

// One pinhole view: world-to-camera pose as a row-major 3x4 [R | t] (x_cam = R x_world + t,
// OpenCV axes: +x right, +y down, +z forward) and intrinsics in pixels of the rendered image.
// Pixel centres sit at (i + 0.5, j + 0.5); a point projects to u = fx * x / z + cx.
struct RasterCamera {
  float viewmat[12];  // [3, 4] row-major cam_from_world
  float fx = 0.f;
  float fy = 0.f;
  float cx = 0.f;
  float cy = 0.f;
  int width = 0;
  int height = 0;
  float near_plane = 0.01f;  // Gaussians with camera z outside [near, far] are culled
  float far_plane = 1e10f;
};

// The per-view camera gradient buffer of a backward pass: dL/d(viewmat) as a row-major 4x4
// (row 3 zero) in [0, 16), then dL/d(fx, fy, cx, cy) in [16, 20).
constexpr int kViewMatrixGradientSize = 16;
constexpr int kCameraGradientSize = 20;

// Gaussian parameters in device memory, stored pre-activation (structure of arrays; the
// layout of gs_trainer/render/backend.h's GaussianParams, so uploads are plain copies).
struct DeviceGaussians {
  const float* means = nullptr;          // [N, 3] world position
  const float* quats = nullptr;          // [N, 4] unnormalised (w, x, y, z)
  const float* log_scales = nullptr;     // [N, 3] log std-dev along the local axes
  const float* opacity_logits = nullptr;  // [N]    logit of the opacity
  const float* sh = nullptr;             // [N, K, 3] SH coefficient k of channel c at (i*K + k)*3 + c; k = 0 is DC
  int num_sh_coeffs = 1;                 // K = (max_degree + 1)^2 of the storage (1, 4, 9 or 16)
  int num_gaussians = 0;
};

// Gradients of the same blocks; every backward launcher *adds* into these, so the caller
// zeroes them once per iteration and several passes (SH, projection, regularisers) accumulate.
struct DeviceGaussianGrads {
  float* v_means = nullptr;          // [N, 3]
  float* v_quats = nullptr;          // [N, 4]
  float* v_log_scales = nullptr;     // [N, 3]
  float* v_opacity_logits = nullptr;  // [N]
  float* v_sh = nullptr;             // [N, K, 3]
};

}  // namespace cuda
}  // namespace salientgs
