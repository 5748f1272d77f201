// SPDX-License-Identifier: BSD-3-Clause
// Compile-time constants of the rasterizer, with the reason for each (design doc sections 2-5),
// shared by the CPU reference and the CUDA kernels. nvcc-free.
#pragma once

namespace salientgs {

// The thresholds of gaussian_splatting.md sections 2-4, defined once: the CPU reference renderer
// (gs_trainer/render/cpu, double) uses these, the kernels their float copies below (each cast
// is exactly the float literal of the same decimal).
namespace raster {

// 16x16 pixel tiles, one CUDA block (256 threads, one per pixel) per tile (DGR, gsplat).
constexpr int kTileSize = 16;
// Low-pass dilation of the 2D covariance in px^2 (EWA anti-aliasing floor, 3DGS/gsplat).
constexpr double kEps2d = 0.3;
// Alpha below this is skipped: it cannot change an 8-bit pixel (3DGS's 1/255).
constexpr double kAlphaMin = 1.0 / 255.0;
// Alpha is clamped here so that two maximal hits terminate a pixel: (1 - 0.99)^2 = 1e-4 (gsplat).
constexpr double kAlphaMax = 0.99;
// Compositing stops (without the Gaussian that would cross it) once T would drop below this.
constexpr double kTransmittanceMin = 1e-4;
// Upper bound of the opacity-aware screen extent in standard deviations (StopThePop, gsplat-HEAD):
// at the box edge alpha equals 1/255, so the box truncates nothing the 1/255 skip would keep.
constexpr double kMaxExtentSigma = 3.33;
// The FoV band inside which J is evaluated unclamped: 1.3 x the half-FoV (30 % margin).
constexpr double kFovClampMargin = 0.3;
// SH: at most degree 3 = 16 coefficients per channel.
constexpr int kMaxShDegree = 3;
constexpr int kMaxShCoeffs = 16;

}  // namespace raster

namespace cuda {

constexpr int kTileSize = raster::kTileSize;
constexpr int kTileThreads = kTileSize * kTileSize;
constexpr float kEps2d = static_cast<float>(raster::kEps2d);
constexpr float kAlphaMin = static_cast<float>(raster::kAlphaMin);
constexpr float kAlphaMax = static_cast<float>(raster::kAlphaMax);
constexpr float kTransmittanceMin = static_cast<float>(raster::kTransmittanceMin);
constexpr float kMaxExtentSigma = static_cast<float>(raster::kMaxExtentSigma);
constexpr float kFovClampMargin = static_cast<float>(raster::kFovClampMargin);
constexpr int kMaxShDegree = raster::kMaxShDegree;
constexpr int kMaxShCoeffs = raster::kMaxShCoeffs;

}  // namespace cuda
}  // namespace salientgs
