// SPDX-License-Identifier: BSD-3-Clause
// Photometric loss terms on [H, W, 3] images (design doc section 7) and the MCMC regularisers.
// Launchers only; compiles without nvcc. All sums accumulate into caller-zeroed device doubles,
// so a training step never synchronises with the host.
#pragma once

#include <cuda_runtime_api.h>

#include "cuda/include/gs_cuda/raster_types.h"

namespace salientgs {
namespace cuda {

// Normalised 1D Gaussian window of the SSIM (11 taps, sigma 1.5).
constexpr int kSsimWindow = 11;
constexpr int kSsimRadius = kSsimWindow / 2;

// *sum_abs += sum |image - target|; v_image (if not null) += scale * sign(image - target) (sign(0) = 0).
void L1Loss(const float* image /*[H, W, 3]*/, const float* target /*[H, W, 3]*/, int width, int height,
            float scale, double* sum_abs /*[1]*/, float* v_image /*[H, W, 3] or null*/, cudaStream_t stream);

// Fused SSIM forward, "valid" windows only (centres at least 5 px from every border; needs W, H >= 11):
// *sum_ssim += sum of the per-channel SSIM over valid centres; the three per-centre partial maps
// dS/dmu_x (moments folded in), dS/dE[x^2], dS/dE[xy] are written to `partials` [3 maps, 3 channels,
// H, W] (zero at invalid centres) for SsimBackward.
void SsimForward(const float* image /*[H, W, 3]*/, const float* target /*[H, W, 3]*/, int width, int height,
                 double* sum_ssim /*[1]*/, float* partials /*[3, 3, H, W]*/, cudaStream_t stream);

// v_image += scale * d(sum_ssim)/d(image), from SsimForward's partial maps (three separable
// 11x11 convolutions of the partials, fused with the moment chain rule).
void SsimBackward(const float* image /*[H, W, 3]*/, const float* target /*[H, W, 3]*/, int width, int height,
                  const float* partials /*[3, 3, H, W]*/, float scale, float* v_image /*[H, W, 3]*/,
                  cudaStream_t stream);

// MCMC regularisers on activated values over n Gaussians: *sum_opacity += sum_i sigmoid(logit_i),
// *sum_scale += sum_{i,axis} exp(log_s); v_logit += opacity_weight * o (1 - o),
// v_log_scale += scale_weight * s (weights already divided by N and 3N by the caller).
void RegularizerLoss(int n, const float* opacity_logits /*[N]*/, const float* log_scales /*[N, 3]*/,
                     float opacity_weight, float scale_weight, double* sum_opacity /*[1]*/,
                     double* sum_scale /*[1]*/, float* v_opacity_logits /*[N]*/, float* v_log_scales /*[N, 3]*/,
                     cudaStream_t stream);

// One SfM observation of the BA term: a keypoint (pixels) and the index of its track point
// (the layout of the trainer's ReprojectionObservation).
struct ReprojectionObservation {
  float x, y;
  int point;
};
constexpr int kReprojectionL2 = 0;     // rho = sqrt(|r|^2 + epsilon^2)
constexpr int kReprojectionHuber = 1;  // rho = h(r_x) + h(r_y), Huber of width huber_delta
struct ReprojectionTerm {
  float weight = 0.f;
  int penalty = kReprojectionL2;
  float huber_delta = 1.f;
  float epsilon = 1e-2f;
};

// BA term over one view's `count` observations of the track points [P, 3]: sums[0] += sum_j |r_j|,
// sums[1] += sum_j rho(r_j) (0 for points with z <= near); v_camera [kCameraGradientSize] (view
// matrix, then fx, fy, cx, cy) += weight / count * d(sum rho)/d(camera); v_points [P, 3] (null:
// fixed points) += weight / count * d(sum rho)/dX.
void ReprojectionLoss(const ReprojectionObservation* observations, int count, const float* points,
                      const RasterCamera& camera, const ReprojectionTerm& term, double* sums /*[2]*/,
                      float* v_camera, float* v_points, cudaStream_t stream);

}  // namespace cuda
}  // namespace salientgs
