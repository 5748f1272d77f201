// Importance/redundancy scores on hand-made error maps and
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
  // A flat map is 0 (every pixel at Q_l) ...
  for (float x : NormalizeErrorMap(std::vector<float>(20, 0.3f), ImportanceOptions())) EXPECT_EQ(x, 0.f);
  // ... and with a range below the 1e-6 floor, what lies above Q_l saturates (the reference's floor).
  std::vector<float> almost_flat(20, 0.3f);
  almost_flat[7] = 0.3f + 1e-4f;
  const std::vector<float> a = NormalizeErrorMap(almost_flat, ImportanceOptions());
  EXPECT_EQ(a[7], 1.f);
  EXPECT_EQ(a[0], 0.f);
}

TEST(PixelWeightMaps, ThresholdsAtTheViewQuantiles) {
  // n = 6: Q_0.9 at pos 4.5 = 0.8 + 0.5*0.2 = 0.9; Q_0.1 at pos 0.5 = 0.025.
  const std::vector<float> m = {0.f, 0.05f, 0.2f, 0.5f, 0.8f, 1.f};
  const PixelWeightMaps w = ComputePixelWeightMaps(m, ImportanceOptions());
  EXPECT_NEAR(w.tau_hi, 0.9, 1e-6);
  EXPECT_NEAR(w.tau_lo, 0.025, 1e-6);
  // phi_hi(1) = 0.1 / (0.1 + 1e-6), phi_lo(0) = 0.025 / (0.025 + 1e-6).
  const std::vector<double> hi = {0, 0, 0, 0, 0, 0.1 / (0.1 + 1e-6)};
  const std::vector<double> lo = {0.025 / (0.025 + 1e-6), 0, 0, 0, 0, 0};
  for (size_t p = 0; p < m.size(); ++p) {
    EXPECT_NEAR(w.phi_hi[p], hi[p], 1e-6) << p;
    EXPECT_NEAR(w.phi_lo[p], lo[p], 1e-6) << p;
  }
  // n = 8: sorted {0, .01, .05, .2, .5, .8, .95, 1}; Q_0.9 at pos 6.3 = 0.95 + 0.3*0.05 = 0.965;
  // Q_0.1 at pos 0.7 = 0.007.
  const PixelWeightMaps w2 = ComputePixelWeightMaps({0.f, 0.05f, 0.2f, 0.5f, 0.8f, 1.f, 0.95f, 0.01f}, ImportanceOptions());
  EXPECT_NEAR(w2.tau_hi, 0.965, 1e-6);
  EXPECT_NEAR(w2.tau_lo, 0.007, 1e-6);
  EXPECT_NEAR(w2.phi_hi[5], 0.035 / (0.035 + 1e-6), 1e-5);
  EXPECT_NEAR(w2.phi_hi[6], 0.0, 1e-7);
  EXPECT_NEAR(w2.phi_lo[0], 0.007 / (0.007 + 1e-6), 1e-5);
  EXPECT_NEAR(w2.phi_lo[7], 0.0, 1e-7);
  // All-zero M: both thresholds clip to 0; all-one M: tau_lo = 1 - 1e-4 below every pixel.
  for (const float value : {0.f, 1.f}) {
    const PixelWeightMaps flat = ComputePixelWeightMaps(std::vector<float>(10, value), ImportanceOptions());
    for (size_t p = 0; p < 10; ++p) {
      EXPECT_EQ(flat.phi_lo[p], 0.f) << value;
      EXPECT_EQ(flat.phi_hi[p], 0.f) << value;
    }
  }
  // tau_lo stays 1e-4 below tau_hi: with 95 % of the pixels at 0.5, Q_0.1 = Q_0.9 = 0.5.
  std::vector<float> plateau(100, 0.5f);
  for (int p = 0; p < 5; ++p) plateau[p] = 1.f;
  const PixelWeightMaps pw = ComputePixelWeightMaps(plateau, ImportanceOptions());
  EXPECT_NEAR(pw.tau_hi, 0.5, 1e-7);
  EXPECT_NEAR(pw.tau_lo, 0.5 - 1e-4, 1e-7);
  EXPECT_EQ(pw.phi_lo[50], 0.f);
  EXPECT_NEAR(pw.phi_hi[0], 0.5 / (0.5 + 1e-6), 1e-6);
}

// Two views, three Gaussians; Gaussian 2 is culled in view B.
std::vector<ViewAccumulation> HandViews() {
  std::vector<ViewAccumulation> v(2);
  for (auto& x : v) x.Resize(3);
  v[0].sum_phi_hi = {2, 0, 1};
  v[0].sum_phi_lo = {0, 6, 0.5};
  v[0].sum_weight = {2, 3, 2};
  v[0].footprint = {4, 6, 2};
  v[1].sum_phi_hi = {1, 0, 0};
  v[1].sum_phi_lo = {1, 6, 0};
  v[1].sum_weight = {1, 1, 0};
  v[1].footprint = {2, 6, 0};
  return v;
}

TEST(ImportanceScores, SumsOverViewsOverSummedFootprintsByHand) {
  const ImportanceScores s = ComputeImportanceScores(HandViews(), ImportanceOptions());
  EXPECT_EQ(s.num_views, 2);
  // importance = 100 * clip(sum S_hi / (sum A + 1e-6)): 3/6, 0/12, 1/2.
  EXPECT_NEAR(s.importance[0], 100 * 3 / (6 + 1e-6), 1e-4);
  EXPECT_NEAR(s.importance[1], 0.0, 1e-6);
  EXPECT_NEAR(s.importance[2], 100 * 1 / (2 + 1e-6), 1e-4);
  // raw redundancy 1/6, 12/12 -> clipped to 1, 0.5/2 = 0.25 -> min-max over [1/6, 1].
  EXPECT_NEAR(s.redundancy[0], 0.0, 1e-6);
  EXPECT_NEAR(s.redundancy[1], 1.0, 1e-6);
  EXPECT_NEAR(s.redundancy[2], (0.25 - 1.0 / 6) / (1 - 1.0 / 6), 1e-5);
  // Importance saturates at 100 when the hits outnumber the footprint.
  std::vector<ViewAccumulation> v = HandViews();
  v[0].sum_phi_hi[2] = 10;
  EXPECT_FLOAT_EQ(ComputeImportanceScores(v, ImportanceOptions()).importance[2], 100.f);
}

TEST(ImportanceScores, WithoutFootprintNormalisationTheAreaIsOnePerView) {
  ImportanceOptions options;
  options.footprint_normalization = false;
  const ImportanceScores s = ComputeImportanceScores(HandViews(), options);
  // sum S_hi / 2: 3/2 -> clipped, 0, 1/2.
  EXPECT_FLOAT_EQ(s.importance[0], 100.f);
  EXPECT_NEAR(s.importance[1], 0.0, 1e-6);
  EXPECT_NEAR(s.importance[2], 50.0, 1e-4);
  // raw {1/2, 12/2 -> 1, 0.5/2} -> min-max over [0.25, 1].
  EXPECT_NEAR(s.redundancy[0], (0.5 - 0.25) / 0.75, 1e-5);
  EXPECT_NEAR(s.redundancy[1], 1.0, 1e-6);
  EXPECT_NEAR(s.redundancy[2], 0.0, 1e-6);
}

TEST(ImportanceScores, EqualRedundancyIsZeroAndMismatchThrows) {
  std::vector<ViewAccumulation> v = HandViews();
  v[0].sum_phi_lo = {0, 0, 0};
  v[1].sum_phi_lo = {0, 0, 0};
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

// The pixels of a w x h image whose centre sees one isotropic Gaussian at (u, v) with
// alpha = o exp(-d^2 / (2 s2)) >= 1/255 inside its box of half-side r: the hits by hand.
int CountHits(int w, int h, double u, double v, double o, double s2, int r) {
  int hits = 0;
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const double dx = col + 0.5 - u, dy = row + 0.5 - v;
      if (std::abs(dx) > r + 16 || std::abs(dy) > r + 16) continue;  // outside its tiles
      hits += std::min(0.99, o * std::exp(-(dx * dx + dy * dy) / (2 * s2))) >= 1.0 / 255 ? 1 : 0;
    }
  return hits;
}

TEST(CpuImportanceAccumulation, HitsOfOneGaussianByHand) {
  auto backend = CreateCpuBackend(true);
  // sigma_px = 80 * 0.2 / 4 = 4 px, dilated by 0.3 px^2: s2 = 16.3; opacity 0.5, at the image centre.
  backend->Initialize(OneGaussian(0.5f, 0.2f), 1);
  const RenderCamera cam = Camera(64, 64, 80);
  const size_t np = 64 * 64;
  std::vector<float> quarter(np, 0.25f), half(np, 0.5f);
  ViewAccumulation acc;
  backend->AccumulateImportance(cam, 0, {0, 0, 0}, quarter.data(), half.data(), ImportanceAttribution::kHits, &acc);
  ASSERT_EQ(acc.Size(), 1u);
  // The box: r = ceil(e sqrt(16.3)), e = min(3.33, sqrt(2 ln(255 * 0.5))) = 3.11 -> 13.
  const double e = std::min(3.33, std::sqrt(2 * std::log(255 * 0.5)));
  const int r = static_cast<int>(std::ceil(e * std::sqrt(16.3)));
  EXPECT_EQ(r, 13);
  EXPECT_DOUBLE_EQ(acc.footprint[0], r * r);
  // Every pixel within the 1/255 contour (radius sqrt(2 * 16.3 * ln(127.5)) = 12.56 px) is a hit.
  const int hits = CountHits(64, 64, 32, 32, 0.5, 16.3, r);
  EXPECT_EQ(hits, 492);  // the pixel centres (32 + i + 0.5, 32 + j + 0.5) within 12.57 px of (32, 32)
  EXPECT_DOUBLE_EQ(acc.sum_weight[0], hits);
  EXPECT_NEAR(acc.sum_phi_hi[0], 0.25 * hits, 1e-9);
  EXPECT_NEAR(acc.sum_phi_lo[0], 0.5 * hits, 1e-9);
  // The scores: importance 100 * min(1, 0.25 * 492 / 169) = 72.78; redundancy of one Gaussian is 0.
  const ImportanceScores s = ComputeImportanceScores({acc}, ImportanceOptions());
  EXPECT_NEAR(s.importance[0], 100 * 0.25 * 492 / (169 + 1e-6), 1e-3);
  EXPECT_EQ(s.redundancy[0], 0.f);
  // The blend-weight variant weighs each hit by its alpha (one Gaussian: T = 1), i.e. the rendered alpha.
  ViewAccumulation blend;
  backend->AccumulateImportance(cam, 0, {0, 0, 0}, quarter.data(), half.data(), ImportanceAttribution::kBlendWeight,
                                &blend);
  RenderOutput out;
  backend->Render(cam, 0, {0, 0, 0}, &out);
  double alpha_sum = 0;
  for (float a : out.alpha) alpha_sum += a;
  EXPECT_NEAR(blend.sum_weight[0], alpha_sum, 1e-6 * alpha_sum);
  EXPECT_NEAR(blend.sum_phi_hi[0], 0.25 * alpha_sum, 1e-6 * alpha_sum);
  EXPECT_DOUBLE_EQ(blend.footprint[0], acc.footprint[0]);
}

TEST(CpuImportanceAccumulation, HitsStopWhereTheCompositingStops) {
  // Three opaque Gaussians on the optical axis, each 4 px wide on screen. At the four centre
  // pixels (0.71 px off the axis) alpha is 0.985 for each: after the first two T = 2.3e-4, and
  // the third would take it below kTransmittanceMin, so the compositing stops there and the
  // third gets no hit.
  GaussianParams p;
  p.sh_degree = 0;
  p.Resize(3);
  const float zs[3] = {3.f, 3.5f, 4.f};
  for (int i = 0; i < 3; ++i) {
    p.means[i * 3 + 2] = zs[i];
    for (int a = 0; a < 3; ++a) p.log_scales[i * 3 + a] = std::log(0.2f * zs[i]);  // 4 px at f = 20
    p.quats[i * 4] = 1;
    p.opacity_logits[i] = 8.f;  // o = 0.99966
  }
  auto backend = CreateCpuBackend(true);
  backend->Initialize(p, 3);
  const RenderCamera cam = Camera(32, 32, 20);
  // phi_hi: the four pixels around the centre; phi_lo: everywhere.
  std::vector<float> centre(32 * 32, 0.f), ones(32 * 32, 1.f);
  for (int row : {15, 16})
    for (int col : {15, 16}) centre[row * 32 + col] = 1.f;
  ViewAccumulation hits, blend;
  backend->AccumulateImportance(cam, 0, {0, 0, 0}, centre.data(), ones.data(), ImportanceAttribution::kHits, &hits);
  backend->AccumulateImportance(cam, 0, {0, 0, 0}, centre.data(), ones.data(), ImportanceAttribution::kBlendWeight,
                                &blend);
  // The two in front are hit at all four centre pixels, the third at none of them ...
  EXPECT_DOUBLE_EQ(hits.sum_phi_hi[0], 4.0);
  EXPECT_DOUBLE_EQ(hits.sum_phi_hi[1], 4.0);
  EXPECT_DOUBLE_EQ(hits.sum_phi_hi[2], 0.0);
  // ... but off-centre, where the front ones are faint, it is.
  EXPECT_GT(hits.sum_weight[2], 0.0);
  EXPECT_LT(hits.sum_weight[2], hits.sum_weight[0]);
  // The front one is hit wherever its alpha reaches 1/255 (nothing lies before it).
  EXPECT_DOUBLE_EQ(hits.footprint[0], hits.footprint[2]);
  EXPECT_DOUBLE_EQ(hits.sum_weight[0], CountHits(32, 32, 16, 16, 0.99966, 16.3, static_cast<int>(std::sqrt(hits.footprint[0]))));
  // Blend weights telescope to the rendered alpha.
  RenderOutput out;
  backend->Render(cam, 0, {0, 0, 0}, &out);
  double alpha_sum = 0;
  for (float a : out.alpha) alpha_sum += a;
  EXPECT_NEAR(blend.sum_weight[0] + blend.sum_weight[1] + blend.sum_weight[2], alpha_sum, 1e-6 * alpha_sum);
}

TEST(CpuImportanceAccumulation, ScoresFollowTheErrorHalves) {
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
  backend->AccumulateImportance(cam, 0, {0, 0, 0}, right.data(), left.data(), ImportanceAttribution::kHits, &acc);
  // Left Gaussians (0, 2) live in the left half, the right one (1) in the right half.
  EXPECT_NEAR(acc.sum_phi_lo[0], acc.sum_weight[0], 1e-3 * acc.sum_weight[0]);
  EXPECT_NEAR(acc.sum_phi_hi[1], acc.sum_weight[1], 1e-3 * acc.sum_weight[1]);
  EXPECT_NEAR(acc.sum_phi_hi[0], 0.0, 1e-3 * acc.sum_weight[0]);
  EXPECT_GT(acc.sum_weight[2], 0.0);
  // The scores end to end: importance only for the right one, redundancy highest on the left.
  const ImportanceScores s = ComputeImportanceScores({acc}, ImportanceOptions());
  EXPECT_GT(s.importance[1], 50.f);
  EXPECT_LT(s.importance[0], 0.1f);
  EXPECT_LT(s.importance[2], 0.5f * s.importance[1]);  // the front one reaches a little into the right half
  EXPECT_EQ(s.redundancy[1], 0.f);
  EXPECT_GT(s.redundancy[0], 0.5f);
}

}  // namespace
}  // namespace salientgs
