// Importance/redundancy scores (issue 6) on hand-made error maps and
// footprints against values computed by hand, and the CPU backend's
// per-pixel blend-weight accumulation against the render it mirrors.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "colmap_ext/util/logging.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/strategy/importance_scores.h"

namespace salientgs {
namespace {

TEST(Quantile, LinearInterpolationBetweenOrderStatistics) {
  const std::vector<float> v = {5, 1, 4, 2, 3};
  EXPECT_NEAR(Quantile(v, 0.0), 1.0, 1e-6);
  EXPECT_NEAR(Quantile(v, 0.1), 1.4, 1e-6);  // pos 0.4 between 1 and 2
  EXPECT_NEAR(Quantile(v, 0.5), 3.0, 1e-6);
  EXPECT_NEAR(Quantile(v, 0.9), 4.6, 1e-6);
  EXPECT_NEAR(Quantile(v, 1.0), 5.0, 1e-6);
  EXPECT_NEAR(Quantile({7.f}, 0.3), 7.0, 1e-6);
  EXPECT_THROW(Quantile({}, 0.5), Error);
}

TEST(ErrorMap, MeanAbsoluteRgbError) {
  const std::vector<float> a = {0.1f, 0.2f, 0.3f, 1, 1, 1};
  const std::vector<float> b = {0.4f, 0.2f, 0.0f, 0, 1, 0.4f};
  const std::vector<float> e = ErrorMap(a, b);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR(e[0], (0.3 + 0 + 0.3) / 3, 1e-6);
  EXPECT_NEAR(e[1], (1 + 0 + 0.6) / 3, 1e-6);
  EXPECT_THROW(ErrorMap(a, {0, 0, 0}), Error);
}

TEST(NormalizeErrorMap, RobustQuantileClip) {
  // e = 0..10: Q_0.05 at pos 0.5 = 0.5, Q_0.90 at pos 9 = 9.
  std::vector<float> e(11);
  std::iota(e.begin(), e.end(), 0.f);
  const std::vector<float> m = NormalizeErrorMap(e, ImportanceOptions());
  EXPECT_EQ(m[0], 0.f);
  EXPECT_NEAR(m[1], 0.5 / 8.5, 1e-6);
  EXPECT_NEAR(m[5], 4.5 / 8.5, 1e-6);
  EXPECT_EQ(m[9], 1.f);
  EXPECT_EQ(m[10], 1.f);
  // A flat map has nothing to rank.
  for (float x : NormalizeErrorMap(std::vector<float>(20, 0.3f), ImportanceOptions())) EXPECT_EQ(x, 0.f);
}

TEST(PixelWeightMaps, ThresholdsAtTheViewQuantiles) {
  // n = 6: Q_0.9 at pos 4.5 = 0.8 + 0.5*0.2 = 0.9; Q_0.1 at pos 0.5 = 0.025.
  const std::vector<float> m = {0.f, 0.05f, 0.2f, 0.5f, 0.8f, 1.f};
  const PixelWeightMaps w = ComputePixelWeightMaps(m, ImportanceOptions());
  EXPECT_NEAR(w.tau_hi, 0.9, 1e-6);
  EXPECT_NEAR(w.tau_lo, 0.025, 1e-6);
  const std::vector<float> hi = {0, 0, 0, 0, 0, 1};
  const std::vector<float> lo = {1, 0, 0, 0, 0, 0};
  for (size_t p = 0; p < m.size(); ++p) {
    EXPECT_NEAR(w.phi_hi[p], hi[p], 1e-5) << p;
    EXPECT_NEAR(w.phi_lo[p], lo[p], 1e-5) << p;
  }
  // A non-trivial value: M = 0.95 among these gives (0.95 - 0.9) / 0.1 = 0.5.
  const PixelWeightMaps w2 = ComputePixelWeightMaps({0.f, 0.05f, 0.2f, 0.5f, 0.8f, 1.f, 0.95f, 0.01f}, ImportanceOptions());
  // n = 8: sorted {0, .01, .05, .2, .5, .8, .95, 1}; Q_0.9 at pos 6.3 = 0.95 + 0.3*0.05 = 0.965;
  // Q_0.1 at pos 0.7 = 0.007.
  EXPECT_NEAR(w2.tau_hi, 0.965, 1e-6);
  EXPECT_NEAR(w2.tau_lo, 0.007, 1e-6);
  EXPECT_NEAR(w2.phi_hi[5], (1 - 0.965) / (1 - 0.965), 1e-5);
  EXPECT_NEAR(w2.phi_hi[6], 0.0, 1e-6);
  EXPECT_NEAR(w2.phi_lo[0], 1.0, 1e-5);
  EXPECT_NEAR(w2.phi_lo[7], 0.0, 1e-6);
  // All-zero M: tau_lo = 0, no redundant pixels and no division by zero.
  const PixelWeightMaps flat = ComputePixelWeightMaps(std::vector<float>(10, 0.f), ImportanceOptions());
  for (size_t p = 0; p < 10; ++p) EXPECT_EQ(flat.phi_lo[p], 0.f);
}

// Two views, three Gaussians; Gaussian 2 is culled in view B.
std::vector<ViewAccumulation> HandViews() {
  std::vector<ViewAccumulation> v(2);
  for (auto& x : v) x.Resize(3);
  v[0].sum_w_phi_hi = {2, 0, 1};
  v[0].sum_w_phi_lo = {0, 6, 0.5};
  v[0].sum_w = {2, 3, 2};
  v[0].footprint = {4, 6, 2};
  v[1].sum_w_phi_hi = {1, 0, 0};
  v[1].sum_w_phi_lo = {1, 0, 0};
  v[1].sum_w = {1, 1, 0};
  v[1].footprint = {2, 6, 0};
  return v;
}

TEST(ImportanceScores, FootprintNormalisedMeansByHand) {
  const ImportanceScores s = ComputeImportanceScores(HandViews(), ImportanceOptions());
  EXPECT_EQ(s.num_views, 2);
  // importance = 100 * mean_views(S_hi / A): (2/4 + 1/2)/2, 0, (1/2 + 0)/2.
  EXPECT_NEAR(s.importance[0], 50.0, 1e-4);
  EXPECT_NEAR(s.importance[1], 0.0, 1e-6);
  EXPECT_NEAR(s.importance[2], 25.0, 1e-4);
  // raw redundancy sums: 0 + 1/2, 6/6 + 0, 0.5/2 + 0 = {0.5, 1, 0.25} -> min-max.
  EXPECT_NEAR(s.redundancy[0], 0.25 / 0.75, 1e-6);
  EXPECT_NEAR(s.redundancy[1], 1.0, 1e-6);
  EXPECT_NEAR(s.redundancy[2], 0.0, 1e-6);
}

TEST(ImportanceScores, WithoutFootprintNormalisationUsesRawSums) {
  ImportanceOptions options;
  options.footprint_normalization = false;
  const ImportanceScores s = ComputeImportanceScores(HandViews(), options);
  EXPECT_NEAR(s.importance[0], 150.0, 1e-4);
  EXPECT_NEAR(s.importance[1], 0.0, 1e-6);
  EXPECT_NEAR(s.importance[2], 50.0, 1e-4);
  // raw {1, 6, 0.5} -> min-max.
  EXPECT_NEAR(s.redundancy[0], 0.5 / 5.5, 1e-6);
  EXPECT_NEAR(s.redundancy[1], 1.0, 1e-6);
  EXPECT_NEAR(s.redundancy[2], 0.0, 1e-6);
}

TEST(ImportanceScores, EqualRedundancyIsZeroAndMismatchThrows) {
  std::vector<ViewAccumulation> v = HandViews();
  v[0].sum_w_phi_lo = {0, 0, 0};
  v[1].sum_w_phi_lo = {0, 0, 0};
  for (float r : ComputeImportanceScores(v, ImportanceOptions()).redundancy) EXPECT_EQ(r, 0.f);
  v[1].Resize(4);
  EXPECT_THROW(ComputeImportanceScores(v, ImportanceOptions()), Error);
  EXPECT_THROW(ComputeImportanceScores({}, ImportanceOptions()), Error);
}

// One isotropic Gaussian straight ahead: sigma_px = f * s / z.
GaussianParams OneGaussian(float opacity, float scale, float x = 0) {
  GaussianParams p;
  p.sh_degree = 0;
  p.Resize(1);
  p.means = {x, 0, 4};
  p.log_scales = {std::log(scale), std::log(scale), std::log(scale)};
  p.quats = {1, 0, 0, 0};
  p.opacity_logits = {std::log(opacity / (1 - opacity))};
  return p;
}

RenderCamera Camera(int w, int h, float f) {
  RenderCamera c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = f;
  c.cx = w / 2.f;
  c.cy = h / 2.f;
  return c;
}

TEST(CpuImportanceAccumulation, BlendWeightsOfOneGaussianByHand) {
  auto backend = CreateCpuBackend(false);
  // sigma_px = 80 * 0.2 / 4 = 4 px; opacity 0.5. sum_p w = 0.5 * sum_p exp(-r^2/(2 s^2)) with the
  // 2D covariance dilated by 0.3 px^2: 0.5 * 2 pi (16.3) ~= 51.2 (minus the < 1/255 tail).
  backend->Initialize(OneGaussian(0.5f, 0.2f), 1);
  const RenderCamera cam = Camera(64, 64, 80);
  const size_t np = 64 * 64;
  std::vector<float> ones(np, 1.f), half(np, 0.5f), zero(np, 0.f);
  ViewAccumulation acc;
  backend->AccumulateImportance(cam, 0, {0, 0, 0}, ones.data(), half.data(), &acc);
  ASSERT_EQ(acc.Size(), 1u);
  EXPECT_NEAR(acc.sum_w[0], 0.5 * 2 * M_PI * 16.3, 0.02 * 51.2);
  EXPECT_NEAR(acc.sum_w_phi_hi[0], acc.sum_w[0], 1e-6 * acc.sum_w[0]);
  EXPECT_NEAR(acc.sum_w_phi_lo[0], 0.5 * acc.sum_w[0], 1e-6 * acc.sum_w[0]);
  // Footprint: pi r_x r_y with the rasterizer's radius, r = ceil(e sqrt(16.3)), e <= 3.33.
  EXPECT_GT(acc.footprint[0], M_PI * 9 * 9);
  EXPECT_LE(acc.footprint[0], M_PI * 14 * 14);
  // With one Gaussian w is the rendered alpha at every pixel.
  RenderOutput out;
  backend->Render(cam, 0, {0, 0, 0}, &out);
  double alpha_sum = 0;
  for (float a : out.alpha) alpha_sum += a;
  EXPECT_NEAR(acc.sum_w[0], alpha_sum, 1e-4 * alpha_sum);
}

TEST(CpuImportanceAccumulation, SplitsPixelsBetweenGaussiansAndSumsToAlpha) {
  // Two Gaussians side by side, a third in front overlapping the left one.
  GaussianParams p;
  p.sh_degree = 0;
  p.Resize(3);
  const float xs[3] = {-1.f, 1.f, -0.5f}, zs[3] = {4.f, 4.f, 3.f};
  for (int i = 0; i < 3; ++i) {
    p.means[i * 3] = xs[i];
    p.means[i * 3 + 2] = zs[i];
    for (int a = 0; a < 3; ++a) p.log_scales[i * 3 + a] = std::log(0.2f);
    p.quats[i * 4] = 1;
    p.opacity_logits[i] = 0.5f;
  }
  auto backend = CreateCpuBackend(false);
  backend->Initialize(p, 3);
  const RenderCamera cam = Camera(96, 48, 60);
  const size_t np = 96 * 48;
  // phi_hi marks the right half of the image, phi_lo the left half.
  std::vector<float> right(np, 0.f), left(np, 0.f);
  for (size_t pix = 0; pix < np; ++pix) (pix % 96 >= 48 ? right : left)[pix] = 1.f;
  ViewAccumulation acc;
  backend->AccumulateImportance(cam, 0, {0, 0, 0}, right.data(), left.data(), &acc);
  // sum_i w_ip = 1 - T_final(p) = alpha(p): the weights telescope.
  RenderOutput out;
  backend->Render(cam, 0, {0, 0, 0}, &out);
  double alpha_sum = 0, w_sum = 0;
  for (float a : out.alpha) alpha_sum += a;
  for (double w : acc.sum_w) w_sum += w;
  EXPECT_NEAR(w_sum, alpha_sum, 1e-4 * alpha_sum);
  // Left Gaussians (0, 2) live in the left half, the right one (1) in the right half.
  EXPECT_NEAR(acc.sum_w_phi_lo[0], acc.sum_w[0], 1e-3 * acc.sum_w[0]);
  EXPECT_NEAR(acc.sum_w_phi_hi[1], acc.sum_w[1], 1e-3 * acc.sum_w[1]);
  EXPECT_NEAR(acc.sum_w_phi_hi[0], 0.0, 1e-3 * acc.sum_w[0]);
  // The front Gaussian occludes the left one, which then gets less blend weight than its twin on the right.
  EXPECT_GT(acc.sum_w[2], 0.0);
  EXPECT_LT(acc.sum_w[0], acc.sum_w[1]);
  // The scores end to end: every Gaussian visible, importance only for the right one.
  const ImportanceScores s = ComputeImportanceScores({acc}, ImportanceOptions());
  EXPECT_GT(s.importance[1], 5.f);  // ~100 * 0.62 * 2 pi 9.3 / (pi 11^2) ~= 9.5
  EXPECT_LT(s.importance[0], 0.1f);
}

}  // namespace
}  // namespace salientgs
