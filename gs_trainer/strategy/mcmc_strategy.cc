#include "gs_trainer/strategy/mcmc_strategy.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "colmap_ext/util/logging.h"

namespace salientgs {

bool McmcOptions::Check() const {
  CHECK_OPTION_GE(cap_max, 1);
  CHECK_OPTION_GE(refine_every, 1);
  CHECK_OPTION_GE(refine_stop, refine_start);
  CHECK_OPTION_GT(min_opacity, 0.0);
  CHECK_OPTION_GE(growth_rate, 0.0);
  return true;
}

SplitResult McmcSplit(double opacity, int n, double min_opacity) {
  n = std::max(1, std::min(n, kMaxSplitCount));
  // Binomial coefficients C(i-1, k) built row by row (double is exact to C(50, 25)).
  double o_new = 1.0 - std::pow(1.0 - opacity, 1.0 / n);
  o_new = std::min(std::max(o_new, min_opacity), 1.0 - static_cast<double>(FLT_EPSILON));
  double denom = 0;
  std::vector<double> row = {1.0};  // C(0, .)
  for (int i = 1; i <= n; ++i) {
    for (int k = 0; k <= i - 1; ++k) {
      const double sign = (k % 2 == 0) ? 1.0 : -1.0;
      denom += row[k] * sign * std::pow(o_new, k + 1) / std::sqrt(k + 1.0);
    }
    std::vector<double> next(row.size() + 1, 1.0);
    for (size_t k = 1; k < row.size(); ++k) next[k] = row[k - 1] + row[k];
    row.swap(next);
  }
  SplitResult r;
  r.opacity = o_new;
  r.scale_factor = opacity / denom;
  return r;
}

McmcStrategy::McmcStrategy(const McmcOptions& options, std::unique_ptr<GaussianSampler> sampler)
    : options_(options), sampler_(std::move(sampler)) {
  THROW_CHECK_MSG(options_.Check(), "invalid MCMC options");
  THROW_CHECK(sampler_ != nullptr);
}

bool McmcStrategy::IsRefineIteration(int iteration) const {
  return iteration > options_.refine_start && iteration < options_.refine_stop &&
         iteration % options_.refine_every == 0;
}

void McmcStrategy::AddSplitUpdates(const std::vector<int64_t>& draws, const std::vector<float>& opacities,
                                   PopulationUpdate* update) const {
  // Multiplicity of every drawn source (sorted draws; faster than a map for ~1e5 draws).
  std::vector<int64_t> sorted = draws;
  std::sort(sorted.begin(), sorted.end());
  for (size_t a = 0; a < sorted.size();) {
    size_t b = a;
    while (b < sorted.size() && sorted[b] == sorted[a]) ++b;
    const int64_t idx = sorted[a];
    const int count = static_cast<int>(b - a);
    a = b;
    const double o = opacities[idx];
    const SplitResult s = McmcSplit(o, count + 1, options_.min_opacity);
    update->updated.push_back(idx);
    update->new_opacity_logits.push_back(static_cast<float>(std::log(s.opacity / (1.0 - s.opacity))));
    update->log_scale_deltas.push_back(static_cast<float>(std::log(s.scale_factor)));
    update->reset_moments.push_back(idx);
  }
}

RefineStats McmcStrategy::Relocate(int iteration, Backend* backend, std::mt19937_64* rng) {
  RefineStats stats;
  std::vector<float> opacities;
  backend->ReadOpacities(&opacities);
  SamplerContext ctx{iteration, &opacities, backend};
  const std::vector<int64_t> dead = sampler_->SelectDead(ctx, options_.min_opacity);
  if (dead.empty() || dead.size() == opacities.size()) return stats;
  std::vector<double> weights = sampler_->RelocationWeights(ctx);
  THROW_CHECK_EQ(weights.size(), opacities.size());
  for (int64_t i : dead) weights[i] = 0;
  const std::vector<int64_t> draws = SampleMultinomial(weights, static_cast<int64_t>(dead.size()), rng);
  if (draws.empty()) return stats;
  PopulationUpdate update;
  update.new_count = backend->Count();
  AddSplitUpdates(draws, opacities, &update);
  // Copies of the updated sources go into the dead slots; their moments are zeroed too.
  for (size_t j = 0; j < dead.size(); ++j) {
    update.copy_src.push_back(draws[j]);
    update.copy_dst.push_back(dead[j]);
    update.reset_moments.push_back(dead[j]);
  }
  backend->ApplyPopulationUpdate(update);
  sampler_->OnPopulationUpdate(update);
  stats.relocated = static_cast<int64_t>(dead.size());
  return stats;
}

RefineStats McmcStrategy::Birth(int iteration, Backend* backend, std::mt19937_64* rng) {
  RefineStats stats;
  const int64_t n = backend->Count();
  const int64_t target = std::min<int64_t>({options_.cap_max, backend->Capacity(),
                                            static_cast<int64_t>((1.0 + options_.growth_rate) * n)});
  const int64_t n_new = target - n;
  if (n_new <= 0) return stats;
  std::vector<float> opacities;
  backend->ReadOpacities(&opacities);
  SamplerContext ctx{iteration, &opacities, backend};
  const std::vector<double> weights = sampler_->BirthWeights(ctx);
  THROW_CHECK_EQ(weights.size(), opacities.size());
  const std::vector<int64_t> draws = SampleMultinomial(weights, n_new, rng);
  if (draws.empty()) return stats;
  PopulationUpdate update;
  update.new_count = target;
  AddSplitUpdates(draws, opacities, &update);
  for (int64_t j = 0; j < n_new; ++j) {
    update.copy_src.push_back(draws[j]);
    update.copy_dst.push_back(n + j);
    update.reset_moments.push_back(n + j);
  }
  backend->ApplyPopulationUpdate(update);
  sampler_->OnPopulationUpdate(update);
  stats.born = n_new;
  return stats;
}

RefineStats McmcStrategy::Refine(int iteration, Backend* backend, std::mt19937_64* rng) {
  RefineStats r = Relocate(iteration, backend, rng);
  r.born = Birth(iteration, backend, rng).born;
  return r;
}

}  // namespace salientgs
