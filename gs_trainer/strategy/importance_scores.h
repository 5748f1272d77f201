// Importance and redundancy scores of the paper's importance-guided MCMC
// (ARCHITECTURE.md "Stage 3"). Pipeline for each of K sampled training views:
//   e(p)   = mean over RGB of |render - target|                (ErrorMap)
//   M(p)   = clip((e - Q_l(e)) / (Q_h(e) - Q_l(e)), 0, 1)     (NormalizeErrorMap)
//   tau_hi = Q_0.9(M), tau_lo = Q_0.1(M)
//   phi_hi = max(0, M - tau_hi) / (1 - tau_hi)   ("under-fit" pixels)
//   phi_lo = max(0, tau_lo - M) / tau_lo         ("already well fit" pixels)  (PixelWeightMaps)
// then, per Gaussian i, the rasterizer accumulates over the pixels p it touches
// with its alpha-blend weight w_ip = T_ip * alpha_ip (the same weight that
// colours the pixel): S_hi = sum_p w phi_hi, S_lo = sum_p w phi_lo, S_w = sum_p w
// (ViewAccumulation; CPU reference in gs_trainer/render/cpu/importance.h).
// Finally (ComputeImportanceScores), with A_i = pi * r_x * r_y the projected
// footprint (radius of the rasterizer's box) when footprint_normalization is on:
//   importance_i = 100 * mean_views S_hi / A_i          (0-100 scale)
//   redundancy_i = minmax_i( mean_views S_lo / A_i )     ([0, 1])
// Footprint normalisation keeps big Gaussians from scoring high merely by
// covering many pixels; with it off the raw sums are used (the ablation).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace salientgs {

struct ImportanceOptions {
  double robust_low = 0.05;    // Q_l of the robust normalisation
  double robust_high = 0.90;   // Q_h
  double tau_hi_quantile = 0.9;
  double tau_lo_quantile = 0.1;
  bool footprint_normalization = true;
  bool Check() const;
};

// Quantile q in [0,1] of `values` with linear interpolation between order
// statistics (numpy's default, "type 7"). Throws on an empty input.
double Quantile(std::vector<float> values, double q);

// Per-pixel mean absolute RGB error [H*W] of two rgb images [H*W*3].
std::vector<float> ErrorMap(const std::vector<float>& rendered, const std::vector<float>& target);

// Robust normalisation M of an error map. When Q_h == Q_l (a flat error map)
// there is no structure to rank: M is 0 everywhere.
std::vector<float> NormalizeErrorMap(const std::vector<float>& error, const ImportanceOptions& options);

// phi_hi and phi_lo maps of one view from its normalised error M.
struct PixelWeightMaps {
  std::vector<float> phi_hi;  // [H*W] in [0,1]
  std::vector<float> phi_lo;  // [H*W] in [0,1]
  double tau_hi = 0, tau_lo = 0;
};
// tau_hi == 1 makes phi_hi 0 and tau_lo == 0 makes phi_lo 0 (empty sets, no division by 0).
PixelWeightMaps ComputePixelWeightMaps(const std::vector<float>& normalized_error,
                                       const ImportanceOptions& options);

// What one rasterizer pass over one view returns per Gaussian [N].
struct ViewAccumulation {
  std::vector<double> sum_w_phi_hi;  // sum_p w_ip phi_hi(p)
  std::vector<double> sum_w_phi_lo;  // sum_p w_ip phi_lo(p)
  std::vector<double> sum_w;         // sum_p w_ip (0: not seen in this view)
  std::vector<double> footprint;     // pi * r_x * r_y of the projected box (0: culled)
  void Resize(size_t n);
  size_t Size() const { return sum_w.size(); }
};

struct ImportanceScores {
  std::vector<float> importance;  // [N], 0-100
  std::vector<float> redundancy;  // [N], [0,1] (all 0 when every raw value is equal)
  int num_views = 0;
};

// Combines K >= 1 view accumulations of the same N Gaussians. A view in which
// a Gaussian is culled contributes 0 to its mean (the mean is over all K views).
ImportanceScores ComputeImportanceScores(const std::vector<ViewAccumulation>& views,
                                         const ImportanceOptions& options);

}  // namespace salientgs
