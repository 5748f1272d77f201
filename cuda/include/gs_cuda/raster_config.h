// SPDX-License-Identifier: BSD-3-Clause
// Compile-time constants of the rasterizer, with the reason for each (design doc sections 2-5).
// The CPU backend is the specification: these values mirror its thresholds, and the parity
// tests in tests/cuda fail when the two drift apart.
#pragma once

namespace salientgs {
namespace cuda {

// 16x16 pixel tiles, one CUDA block (256 threads, one per pixel) per tile (DGR, gsplat).
constexpr int kTileSize = 16;
constexpr int kTileThreads = kTileSize * kTileSize;
// Low-pass dilation of the 2D covariance in px^2 (EWA anti-aliasing floor, 3DGS/gsplat).
constexpr float kEps2d = 0.3f;
// Alpha below this is skipped: it cannot change an 8-bit pixel (3DGS's 1/255).
constexpr float kAlphaMin = 1.0f / 255.0f;
// Alpha is clamped here so that two maximal hits terminate a pixel: (1 - 0.99)^2 = 1e-4 (gsplat).
constexpr float kAlphaMax = 0.99f;
// Compositing stops (without the Gaussian that would cross it) once T would drop below this.
constexpr float kTransmittanceMin = 1e-4f;
// Upper bound of the opacity-aware screen extent in standard deviations (StopThePop, gsplat-HEAD):
// at the box edge alpha equals 1/255, so the box truncates nothing the 1/255 skip would keep.
constexpr float kMaxExtentSigma = 3.33f;
// The FoV band inside which J is evaluated unclamped: 1.3 x the half-FoV (30 % margin).
constexpr float kFovClampMargin = 0.3f;
// SH: at most degree 3 = 16 coefficients per channel.
constexpr int kMaxShDegree = 3;
constexpr int kMaxShCoeffs = 16;

}  // namespace cuda
}  // namespace salientgs
