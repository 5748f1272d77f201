#include "gs_trainer/strategy/importance_sampler.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"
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

double NormalizedEffectiveSampleSize(const std::vector<double>& w) {
  double sum = 0, sum_sq = 0;
  for (double x : w) {
    sum += x;
    sum_sq += x * x;
  }
  if (w.empty() || !(sum_sq > 0)) return 0;
  return sum * sum / (static_cast<double>(w.size()) * sum_sq);
}

double TotalVariationDistance(const std::vector<double>& a, const std::vector<double>& b) {
  THROW_CHECK_EQ(a.size(), b.size());
  double sa = 0, sb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sa += a[i];
    sb += b[i];
  }
  if (!(sa > 0) || !(sb > 0)) return 0;
  double tv = 0;
  for (size_t i = 0; i < a.size(); ++i) tv += std::abs(a[i] / sa - b[i] / sb);
  return 0.5 * tv;
}

std::string FormatImportanceDiagnostics(const ImportanceDiagnostics& d) {
  std::ostringstream s;
  s << std::setprecision(3) << "importance pass at iteration " << d.iteration << " (" << d.num_views << " views, "
    << d.num_gaussians << " Gaussians, " << d.seconds << " s): s_imp mean/p50/p90/p99/max " << d.importance_mean
    << "/" << d.importance_p50 << "/" << d.importance_p90 << "/" << d.importance_p99 << "/" << d.importance_max
    << ", " << 100 * d.fraction_above_tau_imp << " % above tau_imp, " << 100 * d.fraction_redundant
    << " % redundant; ESS/N birth " << d.ess_birth << ", relocation " << d.ess_relocation << " (opacity alone "
    << d.ess_opacity << "); birth mass moved from vanilla " << d.tv_birth;
  return s.str();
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

ImportanceSampler::ImportanceSampler(const ImportanceSamplerOptions& options) : options_(options), rng_(options.seed) {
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
  Timer timer;
  SetScores(refresh_(ctx.iteration, ctx.backend, &rng_));
  CheckScoreCount(ctx.opacities->size());
  last_refresh_ = ctx.iteration;
  ++num_refreshes_;
  ComputeDiagnostics(ctx, timer.ElapsedSeconds());
  LOG(INFO) << FormatImportanceDiagnostics(diagnostics_);
}

void ImportanceSampler::ComputeDiagnostics(const SamplerContext& ctx, double seconds) {
  ImportanceDiagnostics& d = diagnostics_;
  const std::vector<float>& imp = scores_.importance;
  const std::vector<float>& o = *ctx.opacities;
  d = ImportanceDiagnostics();
  d.iteration = ctx.iteration;
  d.num_views = scores_.num_views;
  d.num_gaussians = static_cast<int64_t>(imp.size());
  d.seconds = seconds;
  if (imp.empty()) return;
  double sum = 0;
  int64_t above = 0, redundant = 0;
  for (size_t i = 0; i < imp.size(); ++i) {
    sum += imp[i];
    above += imp[i] > options_.tau_imp ? 1 : 0;
    redundant += scores_.redundancy[i] > options_.tau_red ? 1 : 0;
  }
  const double n = static_cast<double>(imp.size());
  d.importance_mean = sum / n;
  d.importance_p50 = Quantile(imp, 0.5);
  d.importance_p90 = Quantile(imp, 0.9);
  d.importance_p99 = Quantile(imp, 0.99);
  d.importance_max = *std::max_element(imp.begin(), imp.end());
  d.fraction_above_tau_imp = above / n;
  d.fraction_redundant = redundant / n;
  const std::vector<double> guided = ImportanceWeights(o, ImportanceFactor(imp, options_.tau_imp), options_.lambda_mix);
  const std::vector<double> opacity(o.begin(), o.end());
  d.ess_opacity = NormalizedEffectiveSampleSize(opacity);
  d.ess_birth = NormalizedEffectiveSampleSize(options_.guided_birth ? guided : opacity);
  d.tv_birth = options_.guided_birth ? TotalVariationDistance(guided, opacity) : 0;
  std::vector<double> live;
  const std::vector<double>& relocation = options_.guided_relocation ? guided : opacity;
  for (size_t i = 0; i < o.size(); ++i) {
    const bool dead = o[i] <= min_opacity_ || (options_.guided_relocation && scores_.redundancy[i] > options_.tau_red);
    if (!dead) live.push_back(relocation[i]);
  }
  d.ess_relocation = NormalizedEffectiveSampleSize(live);
}

void ImportanceSampler::CheckScoreCount(size_t n) const {
  THROW_CHECK_MSG(scores_.importance.size() == n,
                  "importance scores cover " << scores_.importance.size() << " Gaussians but the population has "
                                             << n << " (a population change bypassed OnPopulationUpdate)");
}

std::vector<int64_t> ImportanceSampler::SelectDead(const SamplerContext& ctx, double min_opacity) {
  min_opacity_ = min_opacity;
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
  const size_t old_n = scores_.importance.size(), n = static_cast<size_t>(update.new_count);
  THROW_CHECK_GE(n, old_n);
  scores_.importance.resize(n, 0.f);
  scores_.redundancy.resize(n, 0.f);
  // Sources are never destinations (PopulationUpdate), so the order does not matter.
  for (size_t j = 0; j < update.copy_src.size(); ++j) {
    const int64_t src = update.copy_src[j], dst = update.copy_dst[j];
    const bool relocated = static_cast<size_t>(dst) < old_n;
    scores_.importance[dst] = scores_.importance[src];
    scores_.redundancy[dst] = relocated ? 0.f : scores_.redundancy[src];
  }
}

// values: has_scores, last_refresh, num_refreshes, N, importance[N], redundancy[N] (counters are
// exact in float up to 2^24).
SamplerState ImportanceSampler::State() const {
  SamplerState s;
  s.values = {has_scores_ ? 1.f : 0.f, static_cast<float>(last_refresh_), static_cast<float>(num_refreshes_),
              static_cast<float>(scores_.importance.size())};
  s.values.insert(s.values.end(), scores_.importance.begin(), scores_.importance.end());
  s.values.insert(s.values.end(), scores_.redundancy.begin(), scores_.redundancy.end());
  std::ostringstream rng;
  rng << rng_;
  s.rng = rng.str();
  return s;
}

void ImportanceSampler::RestoreState(const SamplerState& state) {
  if (state.Empty()) return;  // a checkpoint of an older version: scores return with the next pass
  const std::vector<float>& s = state.values;
  THROW_CHECK_MSG(s.size() >= 4 && s.size() == 4 + 2 * static_cast<size_t>(s[3]),
                  "the checkpoint's importance scores are corrupt");
  std::istringstream rng(state.rng);
  rng >> rng_;
  THROW_CHECK_MSG(!rng.fail(), "the checkpoint's importance sampler random state is corrupt");
  has_scores_ = s[0] != 0.f;
  last_refresh_ = static_cast<int>(s[1]);
  num_refreshes_ = static_cast<int>(s[2]);
  const size_t n = static_cast<size_t>(s[3]);
  scores_.importance.assign(s.begin() + 4, s.begin() + 4 + n);
  scores_.redundancy.assign(s.begin() + 4 + n, s.end());
}

}  // namespace salientgs
