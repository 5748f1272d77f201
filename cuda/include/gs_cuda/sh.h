// SPDX-License-Identifier: BSD-3-Clause
// View-dependent colour from real spherical harmonics of degree 0..3 (design doc section 6).
// Launchers only; compiles without nvcc.
#pragma once

#include <cuda_runtime_api.h>

#include "cuda/include/gs_cuda/raster_types.h"

namespace salientgs {
namespace cuda {

// colors[i] = max(0, sum_{k < (degree+1)^2} Y_k(d^) sh[i][k] + 0.5) with d = mean_i - camera centre,
// for Gaussians with radii > 0 (others get 0: the rasterizer never reads them).
void ShForward(const DeviceGaussians& gaussians, const RasterCamera& camera, int degree,
               const int* radii /*[N, 2]*/, float* colors /*[N, 3]*/, cudaStream_t stream);

// From v_colors: adds dL/dsh (bands <= degree; masked per channel where the colour was clamped),
// dL/dmean through the view direction, and (when v_viewmat != nullptr) the camera-centre term of
// the 4x4 row-major view-matrix gradient.
void ShBackward(const DeviceGaussians& gaussians, const RasterCamera& camera, int degree,
                const int* radii /*[N, 2]*/, const float* v_colors /*[N, 3]*/,
                const DeviceGaussianGrads& grads, float* v_viewmat /*[16] or null*/, cudaStream_t stream);

}  // namespace cuda
}  // namespace salientgs
