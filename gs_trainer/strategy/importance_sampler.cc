#include "gs_trainer/strategy/importance_sampler.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/util/logging.h"
#include "gs_trainer/render/backend.h"

namespace salientgs {
namespace {

double Softplus(double x) { return std::max(x, 0.0) + std::log1p(std::exp(-std::abs(x))); }

std::vector<double> OpacityWeights(const SamplerContext& ctx) {
  return std::vector<double>(ctx.opacities->begin(), ctx.opacities->end());
}

}  // namespace

bool ImportanceSamplerOptions::Check() const {
  CHECK_OPTION_GT(tau_imp, 0.0);
  CHECK_OPTION_GE(lambda_mix, 0.0);
  CHECK_OPTION_LE(lambda_mix, 1.0);
  CHECK_OPTION_GE(tau_red, 0.0);
  CHECK_OPTION_LE(tau_red, 1.0);
  return true;
}

std::vector<double> ImportanceFactor(const std::vector<float>& importance, double tau_imp) {
  std::vector<double> f(importance.size());
  double sum = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    f[i] = Softplus((importance[i] - tau_imp) / tau_imp);
    sum += f[i];
  }
  // softplus > 0 everywhere, so the mean is > 0 for any non-empty input.
  if (sum > 0) {
    const double inv_mean = static_cast<double>(f.size()) / sum;
    for (double& v : f) v *= inv_mean;
  }
  return f;
}

std::vector<double> ImportanceWeights(const std::vector<float>& opacities, const std::vector<double>& factor,
                                      double lambda_mix) {
  THROW_CHECK_EQ(opacities.size(), factor.size());
  std::vector<double> w(opacities.size());
  for (size_t i = 0; i < w.size(); ++i) w[i] = ((1.0 - lambda_mix) * opacities[i] + lambda_mix) * factor[i];
  return w;
}

ImportanceSampler::ImportanceSampler(const ImportanceSamplerOptions& options) : options_(options) {
  THROW_CHECK_MSG(options_.Check(), "invalid importance sampler options");
}

void ImportanceSampler::SetScores(ImportanceScores scores) {
  THROW_CHECK_EQ(scores.importance.size(), scores.redundancy.size());
  scores_ = std::move(scores);
  has_scores_ = true;
}

void ImportanceSampler::SetRefresh(int start, int interval, ScoreRefresh refresh) {
  THROW_CHECK_GE(start, 0);
  THROW_CHECK_GE(interval, 1);
  refresh_start_ = start;
  refresh_interval_ = interval;
  refresh_ = std::move(refresh);
}

void ImportanceSampler::MaybeRefresh(const SamplerContext& ctx) {
  if (!refresh_ || ctx.backend == nullptr || ctx.iteration < refresh_start_) return;
  if (last_refresh_ >= 0 && ctx.iteration - last_refresh_ < refresh_interval_) return;
  SetScores(refresh_(ctx.iteration, ctx.backend));
  CheckScoreCount(ctx.opacities->size());
  last_refresh_ = ctx.iteration;
  ++num_refreshes_;
}

void ImportanceSampler::CheckScoreCount(size_t n) const {
  THROW_CHECK_MSG(scores_.importance.size() == n,
                  "importance scores cover " << scores_.importance.size() << " Gaussians but the population has "
                                             << n << " (a population change bypassed OnPopulationUpdate)");
}

std::vector<int64_t> ImportanceSampler::SelectDead(const SamplerContext& ctx, double min_opacity) {
  MaybeRefresh(ctx);
  const std::vector<float>& o = *ctx.opacities;
  const bool use_redundancy = options_.guided_relocation && has_scores_;
  if (use_redundancy) CheckScoreCount(o.size());
  std::vector<int64_t> dead;
  for (size_t i = 0; i < o.size(); ++i) {
    const bool redundant = use_redundancy && scores_.redundancy[i] > options_.tau_red;
    if (o[i] <= min_opacity || redundant) dead.push_back(static_cast<int64_t>(i));
  }
  return dead;
}

std::vector<double> ImportanceSampler::GuidedWeights(const SamplerContext& ctx) const {
  CheckScoreCount(ctx.opacities->size());
  return ImportanceWeights(*ctx.opacities, ImportanceFactor(scores_.importance, options_.tau_imp),
                           options_.lambda_mix);
}

std::vector<double> ImportanceSampler::RelocationWeights(const SamplerContext& ctx) {
  MaybeRefresh(ctx);
  if (!options_.guided_relocation || !has_scores_) return OpacityWeights(ctx);
  return GuidedWeights(ctx);
}

std::vector<double> ImportanceSampler::BirthWeights(const SamplerContext& ctx) {
  MaybeRefresh(ctx);
  if (!options_.guided_birth || !has_scores_) return OpacityWeights(ctx);
  return GuidedWeights(ctx);
}

void ImportanceSampler::OnPopulationUpdate(const PopulationUpdate& update) {
  if (!has_scores_) return;
  const size_t n = static_cast<size_t>(update.new_count);
  THROW_CHECK_GE(n, scores_.importance.size());
  scores_.importance.resize(n, 0.f);
  scores_.redundancy.resize(n, 0.f);
  // Sources are never destinations (PopulationUpdate), so the order does not matter.
  for (size_t j = 0; j < update.copy_src.size(); ++j) {
    scores_.importance[update.copy_dst[j]] = scores_.importance[update.copy_src[j]];
    scores_.redundancy[update.copy_dst[j]] = scores_.redundancy[update.copy_src[j]];
  }
}

}  // namespace salientgs
