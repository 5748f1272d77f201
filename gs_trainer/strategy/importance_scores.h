// Importance and redundancy scores of the paper's importance-guided MCMC, as
// the released reference computes them (docs/paper_parity.md). For each of K
// sampled training views:
//   e(p)   = mean over RGB of |render - target|                      (ErrorMap)
//   M(p)   = clip((e - Q_l(e)) / max(Q_h(e) - Q_l(e), 1e-6), 0, 1)   (NormalizeErrorMap)
//   tau_hi = clip(Q_0.9(M), 0, 1), tau_lo = clip(min(Q_0.1(M), tau_hi - 1e-4), 0, 1)
//   phi_hi = max(0, M - tau_hi) / (1 - tau_hi + 1e-6)   ("under-fit" pixels)
//   phi_lo = max(0, tau_lo - M) / (tau_lo + 1e-6)       ("already well fit" pixels)
//                                                          (ComputePixelWeightMaps)
// then the rasterizer adds, for every Gaussian, phi_hi(p) and phi_lo(p) of
// each pixel p it colours (ViewAccumulation, Backend::AccumulateImportance;
// the attribution weight is 1 per hit, or T*alpha in the blend-weight variant),
// and its footprint A = r_x * r_y (the half-sides of its screen box). Finally
// (ComputeImportanceScores), summed over the K views:
//   importance_i = 100 * clip(sum_v S_hi / (sum_v A + 1e-6), 0, 1)        (0-100 scale)
//   redundancy_i = minmax_i( clip(sum_v S_lo / (sum_v A + 1e-6), 0, 1) )  ([0, 1])
// Footprint normalisation keeps big Gaussians from scoring high merely by
// covering many pixels; without it A is 1 per view (the ablation), and most
// visible Gaussians saturate at 100.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gs_trainer/render/backend.h"

namespace salientgs {

struct ImportanceOptions {
  double robust_low = 0.05;    // Q_l of the robust normalisation
  double robust_high = 0.90;   // Q_h
  double tau_hi_quantile = 0.90;
  double tau_lo_quantile = 0.10;
  bool footprint_normalization = true;
  ImportanceAttribution attribution = ImportanceAttribution::kHits;
  bool Check() const;
};

// Quantile q in [0,1] of `values` with linear interpolation between order
// statistics (numpy's and torch's default, "type 7"). Throws on an empty input.
double Quantile(std::vector<float> values, double q);

// Per-pixel mean absolute RGB error [H*W] of two rgb images [H*W*3].
std::vector<float> ErrorMap(const std::vector<float>& rendered, const std::vector<float>& target);

// Robust normalisation M of an error map (the 1e-6 floor of the range as the
// reference: a flat map becomes 0 where e == Q_l and 1 above it).
std::vector<float> NormalizeErrorMap(const std::vector<float>& error, const ImportanceOptions& options);

// phi_hi and phi_lo maps of one view from its normalised error M.
struct PixelWeightMaps {
  std::vector<float> phi_hi;  // [H*W] in [0,1]
  std::vector<float> phi_lo;  // [H*W] in [0,1]
  double tau_hi = 0, tau_lo = 0;
};
PixelWeightMaps ComputePixelWeightMaps(const std::vector<float>& normalized_error,
                                       const ImportanceOptions& options);

struct ImportanceScores {
  std::vector<float> importance;  // [N], 0-100
  std::vector<float> redundancy;  // [N], [0,1] (all 0 when every raw value is equal)
  int num_views = 0;
};

// Combines K >= 1 view accumulations of the same N Gaussians.
ImportanceScores ComputeImportanceScores(const std::vector<ViewAccumulation>& views,
                                         const ImportanceOptions& options);

}  // namespace salientgs
