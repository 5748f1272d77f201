#include "gs_trainer/strategy/gaussian_sampler.h"

#include <algorithm>

#include "colmap_ext/util/logging.h"

namespace salientgs {

void GaussianSampler::RestoreState(const SamplerState& state) {
  THROW_CHECK_MSG(state.Empty(), "the checkpoint holds sampler state (" << state.values.size()
                                     << " values) that this run's sampler does not keep (other "
                                        "--GsTrain.importance_guidance?)");
}

std::vector<int64_t> OpacitySampler::SelectDead(const SamplerContext& ctx, double min_opacity) {
  std::vector<int64_t> dead;
  const std::vector<float>& o = *ctx.opacities;
  for (size_t i = 0; i < o.size(); ++i)
    if (o[i] <= min_opacity) dead.push_back(static_cast<int64_t>(i));
  return dead;
}

std::vector<double> OpacitySampler::RelocationWeights(const SamplerContext& ctx) {
  return std::vector<double>(ctx.opacities->begin(), ctx.opacities->end());
}

std::vector<double> OpacitySampler::BirthWeights(const SamplerContext& ctx) {
  return std::vector<double>(ctx.opacities->begin(), ctx.opacities->end());
}

std::vector<int64_t> SampleMultinomial(const std::vector<double>& weights, int64_t n, std::mt19937_64* rng) {
  std::vector<double> cdf(weights.size());
  double total = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    THROW_CHECK_MSG(weights[i] >= 0, "negative sampling weight " << weights[i] << " at " << i);
    total += weights[i];
    cdf[i] = total;
  }
  std::vector<int64_t> out;
  if (!(total > 0) || n <= 0) return out;
  out.resize(n);
  std::uniform_real_distribution<double> u(0.0, total);
  for (int64_t j = 0; j < n; ++j) {
    const double r = u(*rng);
    // First index with cdf > r: never an index of zero weight.
    int64_t idx = std::upper_bound(cdf.begin(), cdf.end(), r) - cdf.begin();
    idx = std::min<int64_t>(idx, static_cast<int64_t>(cdf.size()) - 1);
    while (weights[idx] <= 0 && idx > 0) --idx;  // r == total edge case
    out[j] = idx;
  }
  return out;
}

}  // namespace salientgs
