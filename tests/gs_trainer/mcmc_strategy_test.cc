// 3DGS-MCMC invariants: eq. 9, multinomial sampling, relocation/birth
// bookkeeping, Adam-state resets, the cap; plus the CPU backend's noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gs_trainer/render/backend.h"
#include "gs_trainer/render/cpu/noise.h"
#include "gs_trainer/strategy/mcmc_strategy.h"

namespace salientgs {
namespace {

TEST(McmcSplit, PreservesTransparency) {
  for (double o : {0.01, 0.2, 0.5, 0.9, 0.99}) {
    for (int n : {1, 2, 3, 7, 20, 51}) {
      const SplitResult s = McmcSplit(o, n, 1e-9);
      EXPECT_NEAR(1 - std::pow(1 - s.opacity, n), o, 1e-9) << o << " " << n;
      EXPECT_GT(s.scale_factor, 0);
      if (n == 1) {
        EXPECT_NEAR(s.opacity, o, 1e-12);
        EXPECT_NEAR(s.scale_factor, 1.0, 1e-12);
      } else {
        EXPECT_LT(s.opacity, o);
      }
    }
  }
  // Multiplicities beyond 51 are clamped.
  EXPECT_EQ(McmcSplit(0.5, 80).opacity, McmcSplit(0.5, 51).opacity);
  // The clamp at min_opacity.
  EXPECT_NEAR(McmcSplit(0.01, 10, 0.005).opacity, 0.005, 1e-15);
}

TEST(SampleMultinomial, FollowsTheWeightsAndSkipsZeros) {
  std::mt19937_64 rng(1);
  const std::vector<double> w = {0, 1, 0, 3, 0};
  const std::vector<int64_t> draws = SampleMultinomial(w, 40000, &rng);
  ASSERT_EQ(draws.size(), 40000u);
  std::vector<int> counts(5, 0);
  for (int64_t d : draws) ++counts[d];
  EXPECT_EQ(counts[0] + counts[2] + counts[4], 0);
  EXPECT_NEAR(counts[3] / 40000.0, 0.75, 0.01);
  EXPECT_TRUE(SampleMultinomial({0, 0}, 5, &rng).empty());
}

GaussianParams MakeParams(const std::vector<float>& opacities) {
  GaussianParams p;
  p.sh_degree = 1;
  p.Resize(opacities.size());
  for (size_t i = 0; i < opacities.size(); ++i) {
    p.opacity_logits[i] = std::log(opacities[i] / (1 - opacities[i]));
    p.quats[i * 4] = 1;
    for (int a = 0; a < 3; ++a) {
      p.means[i * 3 + a] = static_cast<float>(i);
      p.log_scales[i * 3 + a] = std::log(0.1f);
    }
    p.sh[i * p.K() * 3] = static_cast<float>(i);  // a row tag
  }
  return p;
}

// Marks the optimizer state with ones so resets are visible.
void FillMoments(Backend* backend) {
  OptimizerState s;
  backend->ReadOptimizerState(&s);
  for (auto* p : {&s.m, &s.v})
    for (auto* v : {&p->means, &p->log_scales, &p->quats, &p->opacity_logits, &p->sh}) v->assign(v->size(), 1.f);
  backend->WriteOptimizerState(s);
}

TEST(McmcStrategy, RelocationKeepsTheCountAndMovesDeadOntoLive) {
  auto backend = CreateCpuBackend(false);
  backend->Initialize(MakeParams({0.001f, 0.8f, 0.002f, 0.6f, 0.9f}), 10);
  FillMoments(backend.get());
  McmcOptions options;
  options.cap_max = 10;
  McmcStrategy strategy(options, std::make_unique<OpacitySampler>());
  std::mt19937_64 rng(3);
  const RefineStats stats = strategy.Relocate(600, backend.get(), &rng);
  EXPECT_EQ(stats.relocated, 2);
  EXPECT_EQ(backend->Count(), 5);
  GaussianParams p;
  backend->ReadParameters(&p);
  OptimizerState s;
  backend->ReadOptimizerState(&s);
  std::vector<float> o;
  backend->ReadOpacities(&o);
  for (int dead : {0, 2}) {
    const int src = static_cast<int>(p.sh[dead * p.K() * 3]);  // copied row tag
    EXPECT_TRUE(src == 1 || src == 3 || src == 4) << src;
    EXPECT_EQ(p.means[dead * 3], p.means[src * 3]);
    EXPECT_EQ(p.opacity_logits[dead], p.opacity_logits[src]);
    EXPECT_EQ(s.m.means[dead * 3], 0.f);
    EXPECT_EQ(s.m.means[src * 3], 0.f);
    EXPECT_GT(o[dead], 0.005f);
  }
  // Untouched Gaussians keep their moments.
  int untouched = 0;
  for (int i : {1, 3, 4}) {
    bool is_source = false;
    for (int dead : {0, 2}) is_source |= static_cast<int>(p.sh[dead * p.K() * 3]) == i;
    if (!is_source) {
      ++untouched;
      EXPECT_EQ(s.m.means[i * 3], 1.f);
      EXPECT_EQ(s.v.sh[i * p.K() * 3], 1.f);
    }
  }
  EXPECT_GE(untouched, 1);
}

TEST(McmcStrategy, BirthGrowsByFivePercentUpToTheCap) {
  std::vector<float> opacities(100, 0.5f);
  auto backend = CreateCpuBackend(false);
  backend->Initialize(MakeParams(opacities), 112);
  McmcOptions options;
  options.cap_max = 112;
  McmcStrategy strategy(options, std::make_unique<OpacitySampler>());
  std::mt19937_64 rng(5);
  EXPECT_EQ(strategy.Birth(600, backend.get(), &rng).born, 5);
  EXPECT_EQ(backend->Count(), 105);
  strategy.Birth(700, backend.get(), &rng);
  EXPECT_EQ(backend->Count(), 110);  // floor(1.05 * 105)
  strategy.Birth(800, backend.get(), &rng);
  EXPECT_EQ(backend->Count(), 112);  // capped
  EXPECT_EQ(strategy.Birth(900, backend.get(), &rng).born, 0);
  // Transparency of each source and its copies: 1 - (1 - o')^n == o.
  std::vector<float> o;
  backend->ReadOpacities(&o);
  for (float x : o) EXPECT_LE(x, 0.5f + 1e-6f);
}

TEST(McmcStrategy, RefineIterations) {
  McmcStrategy strategy(McmcOptions(), std::make_unique<OpacitySampler>());
  EXPECT_FALSE(strategy.IsRefineIteration(500));
  EXPECT_TRUE(strategy.IsRefineIteration(600));
  EXPECT_FALSE(strategy.IsRefineIteration(650));
  EXPECT_TRUE(strategy.IsRefineIteration(24900));
  EXPECT_FALSE(strategy.IsRefineIteration(25000));
}

TEST(PositionNoise, GatedByOpacityAndDeterministic) {
  auto a = CreateCpuBackend(false), b = CreateCpuBackend(false);
  const GaussianParams p = MakeParams({0.001f, 0.9f});
  a->Initialize(p, 2);
  b->Initialize(p, 2);
  NoiseConfig noise;
  noise.scale = 100.f;
  noise.seed = 9;
  noise.counter = 4;
  a->AddPositionNoise(noise);
  b->AddPositionNoise(noise);
  GaussianParams pa, pb;
  a->ReadParameters(&pa);
  b->ReadParameters(&pb);
  EXPECT_EQ(pa.means, pb.means);
  const double moved_dead = std::abs(pa.means[0] - p.means[0]) + std::abs(pa.means[1] - p.means[1]);
  const double moved_live = std::abs(pa.means[3] - p.means[3]) + std::abs(pa.means[4] - p.means[4]);
  EXPECT_GT(moved_dead, 1e-3);
  EXPECT_LT(moved_live, 1e-6);
}

TEST(PositionNoise, GeneratorIsStandardNormal) {
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = cpu::NoiseNormal(1, 2, i / 3, i % 3);
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
}

}  // namespace
}  // namespace salientgs
