// The paper's importance-guided sampler (ARCHITECTURE.md "Stage 3"): MCMC
// birth parents and relocation targets are drawn with
//   w_i ∝ ((1 - lambda_mix) sigmoid(o_i) + lambda_mix) * f_i,
//   f_i = softplus((s_imp_i - tau_imp) / tau_imp) / mean_j softplus(...)
// (f at unit mean, so lambda_mix keeps its meaning whatever the score scale),
// and a Gaussian is relocated when its opacity is at most min_opacity (as
// vanilla MCMC) OR its redundancy exceeds tau_red. Until the first scores
// arrive (SetScores) and for every switch turned off it behaves exactly like
// OpacitySampler. Scores follow the population: copies made by relocation and
// birth inherit their source's scores (OnPopulationUpdate).
#pragma once

#include <functional>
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
  bool Check() const;
};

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
  // are replaced by refresh(iteration, ctx.backend) (the importance pass,
  // importance_pass.h). Without it scores only come through SetScores.
  using ScoreRefresh = std::function<ImportanceScores(int iteration, Backend* backend)>;
  void SetRefresh(int start, int interval, ScoreRefresh refresh);
  int num_refreshes() const { return num_refreshes_; }
  const ImportanceScores& scores() const { return scores_; }

  std::vector<int64_t> SelectDead(const SamplerContext& ctx, double min_opacity) override;
  std::vector<double> RelocationWeights(const SamplerContext& ctx) override;
  std::vector<double> BirthWeights(const SamplerContext& ctx) override;
  void OnPopulationUpdate(const PopulationUpdate& update) override;

 private:
  // Throws when the scores no longer match the population.
  void CheckScoreCount(size_t n) const;
  void MaybeRefresh(const SamplerContext& ctx);
  std::vector<double> GuidedWeights(const SamplerContext& ctx) const;

  ImportanceSamplerOptions options_;
  ImportanceScores scores_;
  bool has_scores_ = false;
  ScoreRefresh refresh_;
  int refresh_start_ = 0, refresh_interval_ = 1, last_refresh_ = -1, num_refreshes_ = 0;
};

}  // namespace salientgs
