// The importance-guided sampler: unit-mean softplus factor, the opacity mixing,
// the redundancy dead test, scores following population changes, the switches,
// the per-pass diagnostics, and MCMC with it never exceeding the cap.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "colmap_ext/util/logging.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/strategy/importance_sampler.h"
#include "gs_trainer/strategy/mcmc_strategy.h"

namespace salientgs {
namespace {

TEST(ImportanceFactor, SoftplusAtUnitMean) {
  // softplus(-1), softplus(0), softplus(1) = 0.313262, 0.693147, 1.313262; mean 0.773224.
  const std::vector<double> f = ImportanceFactor({0.f, 5.f, 10.f}, 5.0);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_NEAR(f[0], 0.405137, 1e-5);
  EXPECT_NEAR(f[1], 0.896438, 1e-5);
  EXPECT_NEAR(f[2], 1.698424, 1e-5);
  std::vector<float> many(1000);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0, 100);
  for (float& x : many) x = u(rng);
  const std::vector<double> g = ImportanceFactor(many, 5.0);
  EXPECT_NEAR(std::accumulate(g.begin(), g.end(), 0.0) / g.size(), 1.0, 1e-9);
  // Large scores do not overflow (softplus is linear there).
  const std::vector<double> big = ImportanceFactor({1e6f, 0.f}, 5.0);
  EXPECT_TRUE(std::isfinite(big[0]));
  EXPECT_NEAR(big[0] + big[1], 2.0, 1e-9);
}

TEST(ImportanceWeights, MixesOpacityWithAFloor) {
  const std::vector<double> w = ImportanceWeights({0.f, 1.f, 0.5f}, {2.0, 2.0, 1.0}, 0.05);
  EXPECT_NEAR(w[0], 0.05 * 2.0, 1e-12);  // transparent: only lambda_mix
  EXPECT_NEAR(w[1], 1.0 * 2.0, 1e-7);
  EXPECT_NEAR(w[2], (0.95 * 0.5 + 0.05) * 1.0, 1e-7);
  // lambda_mix = 1 ignores opacity; 0 is proportional to opacity * factor.
  EXPECT_NEAR(ImportanceWeights({0.2f}, {3.0}, 1.0)[0], 3.0, 1e-12);
  EXPECT_NEAR(ImportanceWeights({0.2f}, {3.0}, 0.0)[0], 0.6, 1e-6);
}

ImportanceScores Scores(std::vector<float> importance, std::vector<float> redundancy) {
  ImportanceScores s;
  s.importance = std::move(importance);
  s.redundancy = std::move(redundancy);
  s.num_views = 1;
  return s;
}

TEST(ImportanceDiagnostics, EffectiveSampleSizeAndMassMovedByHand) {
  EXPECT_DOUBLE_EQ(NormalizedEffectiveSampleSize({1, 1, 1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(NormalizedEffectiveSampleSize({3, 0, 0, 0}), 0.25);
  EXPECT_NEAR(NormalizedEffectiveSampleSize({2, 1, 1}), 16.0 / 18.0, 1e-12);
  EXPECT_EQ(NormalizedEffectiveSampleSize({0, 0}), 0.0);
  EXPECT_EQ(NormalizedEffectiveSampleSize({}), 0.0);
  EXPECT_DOUBLE_EQ(TotalVariationDistance({1, 1}, {2, 0}), 0.5);
  EXPECT_DOUBLE_EQ(TotalVariationDistance({1, 3}, {2, 6}), 0.0);
}

TEST(ImportanceDiagnostics, ComputedAtEachPass) {
  ImportanceSamplerOptions so;
  so.tau_imp = 5;
  so.tau_red = 0.9;
  ImportanceSampler sampler(so);
  // Four Gaussians; the fake pass scores two of them, and Gaussian 3 is redundant.
  const std::vector<float> o = {0.5f, 0.5f, 0.5f, 0.001f};
  int passes = 0;
  sampler.SetRefresh(100, 50, [&](int, Backend*, std::mt19937_64*) {
    ++passes;
    ImportanceScores s;
    s.importance = {0, 10, 100, 0};
    s.redundancy = {0, 0, 0.5f, 1};
    s.num_views = 3;
    return s;
  });
  SamplerContext early{50, &o, reinterpret_cast<Backend*>(1)};  // never dereferenced by the fake
  sampler.SelectDead(early, 0.005);
  EXPECT_EQ(sampler.Diagnostics(), nullptr);
  SamplerContext ctx{100, &o, reinterpret_cast<Backend*>(1)};
  sampler.SelectDead(ctx, 0.005);
  ASSERT_NE(sampler.Diagnostics(), nullptr);
  const ImportanceDiagnostics& d = *sampler.Diagnostics();
  EXPECT_EQ(passes, 1);
  EXPECT_EQ(d.iteration, 100);
  EXPECT_EQ(d.num_views, 3);
  EXPECT_EQ(d.num_gaussians, 4);
  EXPECT_NEAR(d.importance_mean, 27.5, 1e-9);
  EXPECT_NEAR(d.importance_p50, 5.0, 1e-6);  // between 0 and 10
  EXPECT_EQ(d.importance_max, 100.0);
  EXPECT_DOUBLE_EQ(d.fraction_above_tau_imp, 0.5);
  EXPECT_DOUBLE_EQ(d.fraction_redundant, 0.25);
  // The guided weights as the sampler draws them; relocation over the live ones (0, 1, 2).
  const std::vector<double> guided = ImportanceWeights(o, ImportanceFactor({0, 10, 100, 0}, 5), 0.05);
  EXPECT_NEAR(d.ess_birth, NormalizedEffectiveSampleSize(guided), 1e-12);
  EXPECT_NEAR(d.ess_relocation, NormalizedEffectiveSampleSize({guided[0], guided[1], guided[2]}), 1e-12);
  EXPECT_NEAR(d.ess_opacity, NormalizedEffectiveSampleSize({0.5, 0.5, 0.5, 0.001}), 1e-6);
  EXPECT_GT(d.tv_birth, 0.3);  // most of the mass goes to Gaussian 2
  EXPECT_NE(FormatImportanceDiagnostics(d).find("importance pass at iteration 100"), std::string::npos);
  // The next pass only after the interval.
  SamplerContext later{140, &o, reinterpret_cast<Backend*>(1)};
  sampler.SelectDead(later, 0.005);
  EXPECT_EQ(passes, 1);
}

TEST(ImportanceSampler, OpacitySamplerUntilScoresArrive) {
  ImportanceSampler sampler{ImportanceSamplerOptions()};
  const std::vector<float> o = {0.001f, 0.5f, 0.9f};
  SamplerContext ctx{0, &o, nullptr};
  EXPECT_EQ(sampler.SelectDead(ctx, 0.005), std::vector<int64_t>({0}));
  const std::vector<double> w = sampler.BirthWeights(ctx);
  EXPECT_NEAR(w[1], 0.5, 1e-7);
  EXPECT_NEAR(w[2], 0.9, 1e-7);
}

TEST(ImportanceSampler, RedundancyJoinsTheDeadSetAndScoresWeight) {
  ImportanceSampler sampler{ImportanceSamplerOptions()};
  const std::vector<float> o = {0.001f, 0.5f, 0.9f, 0.5f};
  sampler.SetScores(Scores({0, 5, 10, 5}, {0.1f, 0.95f, 0.0f, 0.9f}));
  SamplerContext ctx{0, &o, nullptr};
  // 0: transparent; 1: redundancy 0.95 > 0.9; 3: exactly 0.9 is not above.
  EXPECT_EQ(sampler.SelectDead(ctx, 0.005), std::vector<int64_t>({0, 1}));
  const std::vector<double> f = ImportanceFactor({0, 5, 10, 5}, 5.0);
  const std::vector<double> w = sampler.RelocationWeights(ctx);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(w[i], (0.95 * o[i] + 0.05) * f[i], 1e-9) << i;
  EXPECT_EQ(sampler.BirthWeights(ctx), w);
  // A population that changed behind the sampler's back is an error, not a silent misread.
  const std::vector<float> o5 = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f};
  SamplerContext ctx5{0, &o5, nullptr};
  EXPECT_THROW(sampler.BirthWeights(ctx5), Error);
}

TEST(ImportanceSampler, SwitchesFallBackToOpacity) {
  ImportanceSamplerOptions options;
  options.guided_birth = false;
  ImportanceSampler no_birth(options);
  options.guided_birth = true;
  options.guided_relocation = false;
  ImportanceSampler no_relocation(options);
  const std::vector<float> o = {0.3f, 0.6f};
  for (ImportanceSampler* s : {&no_birth, &no_relocation}) s->SetScores(Scores({0, 50}, {1.f, 0.f}));
  SamplerContext ctx{0, &o, nullptr};
  const std::vector<double> opacity = {o[0], o[1]};
  EXPECT_EQ(no_birth.BirthWeights(ctx), opacity);
  EXPECT_NE(no_birth.RelocationWeights(ctx), opacity);
  EXPECT_EQ(no_birth.SelectDead(ctx, 0.005), std::vector<int64_t>({0}));  // redundancy 1 > 0.9
  EXPECT_EQ(no_relocation.RelocationWeights(ctx), opacity);
  EXPECT_NE(no_relocation.BirthWeights(ctx), opacity);
  EXPECT_TRUE(no_relocation.SelectDead(ctx, 0.005).empty());
}

TEST(ImportanceSampler, ScoresFollowCopiesAndBirths) {
  ImportanceSampler sampler{ImportanceSamplerOptions()};
  sampler.SetScores(Scores({1, 2, 3}, {0.f, 1.f, 0.5f}));
  PopulationUpdate u;
  u.new_count = 5;
  u.copy_src = {2, 0, 2};
  u.copy_dst = {1, 3, 4};
  sampler.OnPopulationUpdate(u);
  EXPECT_EQ(sampler.scores().importance, std::vector<float>({1, 3, 3, 1, 3}));
  // The relocated slot 1 starts with no redundancy (not relocated again before the next pass);
  // births 3 and 4 inherit their parents'.
  EXPECT_EQ(sampler.scores().redundancy, std::vector<float>({0.f, 0.f, 0.5f, 0.f, 0.5f}));
  // The scores survive a checkpoint round trip.
  ImportanceSampler restored{ImportanceSamplerOptions()};
  restored.RestoreState(sampler.State());
  EXPECT_TRUE(restored.HasScores());
  EXPECT_EQ(restored.scores().importance, sampler.scores().importance);
  EXPECT_EQ(restored.scores().redundancy, sampler.scores().redundancy);
  EXPECT_THROW(restored.RestoreState(SamplerState{{1.f, 0.f, 0.f, 3.f, 1.f}, ""}), Error);
  EXPECT_THROW(OpacitySampler().RestoreState(sampler.State()), Error);
}

GaussianParams RandomParams(int n, std::mt19937* rng) {
  GaussianParams p;
  p.sh_degree = 0;
  p.Resize(n);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      p.means[i * 3 + a] = u(*rng);
      p.log_scales[i * 3 + a] = std::log(0.05f);
    }
    p.quats[i * 4] = 1;
    p.opacity_logits[i] = 3 * u(*rng);
  }
  return p;
}

TEST(ImportanceSampler, GuidedMcmcNeverExceedsTheCap) {
  std::mt19937 gen(7);
  const int n0 = 200, cap = 260;
  auto backend = CreateCpuBackend(false);
  backend->Initialize(RandomParams(n0, &gen), cap + 40);  // capacity above the cap on purpose
  McmcOptions options;
  options.cap_max = cap;
  auto owned = std::make_unique<ImportanceSampler>(ImportanceSamplerOptions());
  ImportanceSampler* sampler = owned.get();
  McmcStrategy strategy(options, std::move(owned));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  for (int round = 0; round < 12; ++round) {
    // Fresh scores every other round (as an importance pass would), with ~30 % redundant.
    if (round % 2 == 0) {
      const int64_t n = backend->Count();
      std::vector<float> imp(n), red(n);
      for (int64_t i = 0; i < n; ++i) {
        imp[i] = 100 * u(gen);
        red[i] = u(gen) < 0.3f ? 0.95f : 0.5f * u(gen);
      }
      sampler->SetScores(Scores(imp, red));
    }
    const int64_t before = backend->Count();
    std::vector<float> o;
    backend->ReadOpacities(&o);
    const int64_t expected_dead =
        static_cast<int64_t>(sampler->SelectDead(SamplerContext{0, &o, backend.get()}, options.min_opacity).size());
    const RefineStats stats = strategy.Refine(600 + 100 * round, backend.get(), &rng);
    EXPECT_LE(backend->Count(), cap) << round;
    EXPECT_LE(stats.relocated, before) << round;
    EXPECT_EQ(stats.relocated, expected_dead) << round;
    EXPECT_EQ(backend->Count(), std::min<int64_t>(cap, static_cast<int64_t>(1.05 * before))) << round;
    EXPECT_EQ(static_cast<int64_t>(sampler->scores().importance.size()), backend->Count()) << round;
  }
  EXPECT_EQ(backend->Count(), cap);
  EXPECT_EQ(backend->CountNonFinite(), 0);
}

}  // namespace
}  // namespace salientgs
