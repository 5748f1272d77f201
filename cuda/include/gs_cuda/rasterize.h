// SPDX-License-Identifier: BSD-3-Clause
// Front-to-back alpha compositing of binned Gaussians, one 16x16 block per tile
// (design doc sections 4 and 5.1). Launchers only; compiles without nvcc.
#pragma once

#include <cuda_runtime_api.h>

namespace salientgs {
namespace cuda {

// Inputs shared by the forward and backward passes (device pointers except sizes and background).
struct RasterizeInputs {
  const float* means2d = nullptr;       // [N, 2] pixels
  const float* conics = nullptr;        // [N, 3] (a, b, c)
  const float* opacities = nullptr;     // [N]
  const float* colors = nullptr;        // [N, 3]
  const int* tile_ranges = nullptr;     // [grid_y * grid_x, 2] [start, end) into gaussian_ids
  const int* gaussian_ids = nullptr;    // [P] sorted per tile, front to back
  int width = 0;
  int height = 0;
  float background[3] = {0.f, 0.f, 0.f};
};

// Per-pixel results of the forward pass (device pointers).
struct RasterizeOutputs {
  float* image = nullptr;          // [H, W, 3] C + T bg
  float* alpha = nullptr;          // [H, W] 1 - T (may be null)
  float* final_transmittance = nullptr;  // [H, W] T (saved for backward: 1 - alpha loses digits)
  int* last_contributor = nullptr;  // [H, W] exclusive end of the composited part of the tile list
};

void RasterizeForward(const RasterizeInputs& in, const RasterizeOutputs& out, cudaStream_t stream);

// Gradients into the per-Gaussian screen-space inputs, *added* (warp-reduced atomics).
struct RasterizeGradients {
  float* v_means2d = nullptr;    // [N, 2]
  float* v_conics = nullptr;     // [N, 3]
  float* v_opacities = nullptr;  // [N]
  float* v_colors = nullptr;     // [N, 3]
};

// Back to front over each pixel's composited list. v_image [H, W, 3]; v_alpha [H, W] or null.
void RasterizeBackward(const RasterizeInputs& in, const float* final_transmittance /*[H, W]*/,
                       const int* last_contributor /*[H, W]*/, const float* v_image, const float* v_alpha,
                       const RasterizeGradients& grads, cudaStream_t stream);

// Importance attribution: the forward loop again, adding per Gaussian (sum w phi_hi, sum w phi_lo,
// sum w) over the pixels that composite it into sums [N, 3]; w = 1 per hit, or T * alpha with
// `blend_weight`. phi_hi, phi_lo: [H, W] device pointers.
void AccumulateImportance(const RasterizeInputs& in, const float* phi_hi, const float* phi_lo, bool blend_weight,
                          float* sums, cudaStream_t stream);

}  // namespace cuda
}  // namespace salientgs
