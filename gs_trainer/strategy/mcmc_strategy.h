// 3DGS-MCMC population management (gaussian_splatting.md §9): relocation of
// dead Gaussians onto sampled live ones, then 5 % births up to cap_max, with
// the opacity/scale update of the MCMC paper's eq. 9. Decisions are made on
// the host; the backend applies them as one PopulationUpdate per step.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "gs_trainer/render/backend.h"
#include "gs_trainer/strategy/gaussian_sampler.h"

namespace salientgs {

struct McmcOptions {
  int64_t cap_max = 1500000;
  int refine_start = 500;
  int refine_stop = 25000;
  int refine_every = 100;
  double min_opacity = 0.005;
  double growth_rate = 0.05;
  bool Check() const;
};

// MCMC eq. 9 for a Gaussian copied into `n` (>= 1) Gaussians in all: the
// new opacity o' = 1 - (1-o)^(1/n) (clamped to [min_opacity, 1-eps]) and the
// factor o/denom by which its scales are multiplied.
struct SplitResult {
  double opacity = 0;
  double scale_factor = 1;
};
SplitResult McmcSplit(double opacity, int n, double min_opacity = 0.005);
constexpr int kMaxSplitCount = 51;  // multiplicities are clamped to [1, 51] (gsplat)

struct RefineStats {
  int64_t relocated = 0;
  int64_t born = 0;
};

class McmcStrategy {
 public:
  McmcStrategy(const McmcOptions& options, std::unique_ptr<GaussianSampler> sampler);

  // True for refine iterations: start < it < stop and it % every == 0.
  bool IsRefineIteration(int iteration) const;
  // Relocation then birth (call after the Adam step of `iteration`).
  RefineStats Refine(int iteration, Backend* backend, std::mt19937_64* rng);
  RefineStats Relocate(int iteration, Backend* backend, std::mt19937_64* rng);
  RefineStats Birth(int iteration, Backend* backend, std::mt19937_64* rng);

  GaussianSampler* sampler() { return sampler_.get(); }
  const GaussianSampler* sampler() const { return sampler_.get(); }

 private:
  // Eq. 9 update of the drawn sources (with multiplicity counts+1) into `update`.
  void AddSplitUpdates(const std::vector<int64_t>& draws, const std::vector<float>& opacities,
                       PopulationUpdate* update) const;

  McmcOptions options_;
  std::unique_ptr<GaussianSampler> sampler_;
};

}  // namespace salientgs
