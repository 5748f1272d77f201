// The paper's importance-guided sampler (docs/paper_parity.md): MCMC birth
// parents and relocation targets are drawn with
//   w_i ∝ ((1 - lambda_mix) sigmoid(o_i) + lambda_mix) * f_i,
//   f_i = softplus((s_imp_i - tau_imp) / tau_imp) / mean_j softplus(...)
// (f at unit mean, so lambda_mix keeps its meaning whatever the score scale),
// and a Gaussian is relocated when its opacity is at most min_opacity (as
// vanilla MCMC) OR its redundancy exceeds tau_red. Until the first scores
// arrive (SetScores) and for every switch turned off it behaves exactly like
// OpacitySampler. Scores follow the population between passes, as the released
// reference's: a birth inherits its parent's scores, a relocated slot its
// source's importance and a redundancy of 0 (so it is not relocated again
// before the next pass) (OnPopulationUpdate).
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "gs_trainer/strategy/gaussian_sampler.h"
#include "gs_trainer/strategy/importance_scores.h"

namespace salientgs {

struct ImportanceSamplerOptions {
  double tau_imp = 5.0;      // importance (0-100 scale) at which softplus bends
  double lambda_mix = 0.05;  // opacity-independent share of the weight
  double tau_red = 0.9;      // relocate above this (min-max normalised) redundancy
  bool guided_birth = true;
  bool guided_relocation = true;  // importance-weighted targets + the redundancy test
  uint64_t seed = 0;              // of the sampler's own generator (the passes' view draws)
  bool Check() const;
};

// What an importance pass produced, for the log and training_log.csv.
struct ImportanceDiagnostics {
  int iteration = -1;  // of the pass
  int num_views = 0;
  int64_t num_gaussians = 0;
  double seconds = 0;
  double importance_mean = 0, importance_p50 = 0, importance_p90 = 0, importance_p99 = 0, importance_max = 0;
  double fraction_above_tau_imp = 0;  // s_imp > tau_imp
  double fraction_redundant = 0;      // redundancy > tau_red (relocated at the next refine)
  // Effective sample size (sum w)^2 / (n sum w^2) of the weights, normalised by
  // their count n: 1 for uniform weights, -> 0 for weight on few Gaussians.
  double ess_birth = 0;       // the guided birth weights
  double ess_relocation = 0;  // the guided relocation weights over the live Gaussians
  double ess_opacity = 0;     // plain opacity weights (vanilla MCMC), for comparison
  // Total-variation distance between the guided birth distribution and vanilla MCMC's
  // (opacity): the share of the sampling mass the guidance moves (0: none, 1: all).
  double tv_birth = 0;
};

// Total-variation distance 0.5 sum |p - q| of the distributions proportional to a and b.
double TotalVariationDistance(const std::vector<double>& a, const std::vector<double>& b);

// Normalised effective sample size of non-negative weights (0 when all are 0 or none).
double NormalizedEffectiveSampleSize(const std::vector<double>& weights);
// One line of the log.
std::string FormatImportanceDiagnostics(const ImportanceDiagnostics& d);

// The unit-mean softplus factor f [N] of the importance scores.
std::vector<double> ImportanceFactor(const std::vector<float>& importance, double tau_imp);
// w_i = ((1 - lambda_mix) opacity_i + lambda_mix) * factor_i.
std::vector<double> ImportanceWeights(const std::vector<float>& opacities, const std::vector<double>& factor,
                                      double lambda_mix);

class ImportanceSampler : public GaussianSampler {
 public:
  explicit ImportanceSampler(const ImportanceSamplerOptions& options);

  // Scores of the current population (size must equal the Gaussian count).
  void SetScores(ImportanceScores scores);
  bool HasScores() const { return has_scores_; }
  // Schedule of fresh scores: at the first sampler call of an iteration
  // >= start that is at least `interval` after the last refresh, the scores
  // are replaced by refresh(iteration, ctx.backend, rng) (the importance pass,
  // importance_pass.h; rng: the sampler's own generator, checkpointed with it).
  // Without it scores only come through SetScores.
  using ScoreRefresh = std::function<ImportanceScores(int iteration, Backend* backend, std::mt19937_64* rng)>;
  void SetRefresh(int start, int interval, ScoreRefresh refresh);
  int num_refreshes() const { return num_refreshes_; }
  const ImportanceScores& scores() const { return scores_; }

  std::vector<int64_t> SelectDead(const SamplerContext& ctx, double min_opacity) override;
  std::vector<double> RelocationWeights(const SamplerContext& ctx) override;
  std::vector<double> BirthWeights(const SamplerContext& ctx) override;
  void OnPopulationUpdate(const PopulationUpdate& update) override;
  SamplerState State() const override;
  void RestoreState(const SamplerState& state) override;
  const ImportanceDiagnostics* Diagnostics() const override { return diagnostics_.iteration >= 0 ? &diagnostics_ : nullptr; }

 private:
  // Throws when the scores no longer match the population.
  void CheckScoreCount(size_t n) const;
  void MaybeRefresh(const SamplerContext& ctx);
  void ComputeDiagnostics(const SamplerContext& ctx, double seconds);
  std::vector<double> GuidedWeights(const SamplerContext& ctx) const;

  ImportanceSamplerOptions options_;
  ImportanceScores scores_;
  bool has_scores_ = false;
  ScoreRefresh refresh_;
  int refresh_start_ = 0, refresh_interval_ = 1, last_refresh_ = -1, num_refreshes_ = 0;
  std::mt19937_64 rng_;
  double min_opacity_ = 0.005;  // the last SelectDead's (for the relocation diagnostics)
  ImportanceDiagnostics diagnostics_;
};

}  // namespace salientgs
