// Where MCMC "chooses": which Gaussians are dead, and the weights from which
// relocation targets and birth parents are drawn. The default follows
// 3DGS-MCMC (dead: opacity <= min_opacity; weights proportional to opacity);
// the importance-guided sampler (importance_sampler.h) replaces it through this interface.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace salientgs {

class Backend;
struct ImportanceDiagnostics;
struct PopulationUpdate;

// What a sampler keeps between refine events, for checkpoints.
struct SamplerState {
  std::vector<float> values;  // per-Gaussian state (the importance scores)
  std::string rng;            // its own random generator, as written by operator<<
  bool Empty() const { return values.empty() && rng.empty(); }
};

// What a sampler may look at when asked for weights.
struct SamplerContext {
  int iteration = 0;
  const std::vector<float>* opacities = nullptr;  // sigmoid opacities, [N]
  Backend* backend = nullptr;                     // for scores kept on the device
};

class GaussianSampler {
 public:
  virtual ~GaussianSampler() = default;
  // Indices to relocate, ascending.
  virtual std::vector<int64_t> SelectDead(const SamplerContext& ctx, double min_opacity) = 0;
  // Non-negative weights [N] for relocation targets (dead ones are zeroed by the caller).
  virtual std::vector<double> RelocationWeights(const SamplerContext& ctx) = 0;
  // Non-negative weights [N] for birth parents.
  virtual std::vector<double> BirthWeights(const SamplerContext& ctx) = 0;
  // Told of every population change the strategy applies, so per-Gaussian
  // state a sampler keeps (importance scores) can follow copies and births.
  virtual void OnPopulationUpdate(const PopulationUpdate& /*update*/) {}
  // State for checkpoints (empty: none).
  virtual SamplerState State() const { return {}; }
  // Throws salientgs::Error when `state` does not fit this sampler.
  virtual void RestoreState(const SamplerState& state);
  // What the last importance pass looked like (null: no such sampler or no pass yet).
  virtual const ImportanceDiagnostics* Diagnostics() const { return nullptr; }
};

// 3DGS-MCMC's default.
class OpacitySampler : public GaussianSampler {
 public:
  std::vector<int64_t> SelectDead(const SamplerContext& ctx, double min_opacity) override;
  std::vector<double> RelocationWeights(const SamplerContext& ctx) override;
  std::vector<double> BirthWeights(const SamplerContext& ctx) override;
};

// n draws with replacement from the distribution proportional to `weights`
// (inclusive prefix sum in double + binary search of uniforms). Returns an
// empty vector when every weight is zero.
std::vector<int64_t> SampleMultinomial(const std::vector<double>& weights, int64_t n, std::mt19937_64* rng);

}  // namespace salientgs
