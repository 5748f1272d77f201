#include "gs_trainer/strategy/importance_scores.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

// The reference's guard against empty ranges and empty pixel sets.
constexpr double kRangeFloor = 1e-6;
constexpr double kThresholdGap = 1e-4;

double Clip01(double x) { return std::min(1.0, std::max(0.0, x)); }

}  // namespace

bool ImportanceOptions::Check() const {
  CHECK_OPTION_GE(robust_low, 0.0);
  CHECK_OPTION_LT(robust_low, robust_high);
  CHECK_OPTION_LE(robust_high, 1.0);
  CHECK_OPTION_GE(tau_lo_quantile, 0.0);
  CHECK_OPTION_LT(tau_lo_quantile, tau_hi_quantile);
  CHECK_OPTION_LE(tau_hi_quantile, 1.0);
  return true;
}

double Quantile(std::vector<float> values, double q) {
  THROW_CHECK_MSG(!values.empty(), "quantile of an empty set");
  THROW_CHECK_MSG(q >= 0 && q <= 1, "quantile " << q << " outside [0, 1]");
  const double pos = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  std::nth_element(values.begin(), values.begin() + lo, values.end());
  const double v_lo = values[lo];
  // The (lo+1)-th order statistic is the minimum of the upper part.
  const double v_hi = hi == lo ? v_lo : *std::min_element(values.begin() + lo + 1, values.end());
  return v_lo + (pos - static_cast<double>(lo)) * (v_hi - v_lo);
}

std::vector<float> ErrorMap(const std::vector<float>& rendered, const std::vector<float>& target) {
  THROW_CHECK_EQ(rendered.size(), target.size());
  THROW_CHECK_MSG(rendered.size() % 3 == 0, "rgb image size " << rendered.size() << " is not a multiple of 3");
  std::vector<float> e(rendered.size() / 3);
  for (size_t p = 0; p < e.size(); ++p) {
    float s = 0;
    for (int c = 0; c < 3; ++c) s += std::abs(rendered[p * 3 + c] - target[p * 3 + c]);
    e[p] = s / 3.f;
  }
  return e;
}

std::vector<float> NormalizeErrorMap(const std::vector<float>& error, const ImportanceOptions& options) {
  const double q_l = Quantile(error, options.robust_low);
  const double q_h = Quantile(error, options.robust_high);
  const double inv = 1.0 / std::max(q_h - q_l, kRangeFloor);
  std::vector<float> m(error.size());
  for (size_t p = 0; p < error.size(); ++p) m[p] = static_cast<float>(Clip01((error[p] - q_l) * inv));
  return m;
}

PixelWeightMaps ComputePixelWeightMaps(const std::vector<float>& normalized_error,
                                       const ImportanceOptions& options) {
  PixelWeightMaps out;
  const double q_hi = Quantile(normalized_error, options.tau_hi_quantile);
  const double q_lo = Quantile(normalized_error, options.tau_lo_quantile);
  out.tau_hi = Clip01(q_hi);
  out.tau_lo = Clip01(std::min(q_lo, q_hi - kThresholdGap));
  const double hi_scale = 1.0 / (1.0 - out.tau_hi + kRangeFloor);
  const double lo_scale = 1.0 / (out.tau_lo + kRangeFloor);
  const size_t n = normalized_error.size();
  out.phi_hi.resize(n);
  out.phi_lo.resize(n);
  for (size_t p = 0; p < n; ++p) {
    const double m = normalized_error[p];
    out.phi_hi[p] = static_cast<float>(std::max(0.0, m - out.tau_hi) * hi_scale);
    out.phi_lo[p] = static_cast<float>(std::max(0.0, out.tau_lo - m) * lo_scale);
  }
  return out;
}

ImportanceScores ComputeImportanceScores(const std::vector<ViewAccumulation>& views,
                                         const ImportanceOptions& options) {
  THROW_CHECK_MSG(!views.empty(), "importance scores need at least one view");
  const size_t n = views[0].Size();
  std::vector<double> hi(n, 0.0), lo(n, 0.0), area(n, 0.0);
  for (const ViewAccumulation& v : views) {
    THROW_CHECK_MSG(v.Size() == n && v.sum_phi_hi.size() == n && v.sum_phi_lo.size() == n && v.footprint.size() == n,
                    "view accumulations disagree on the Gaussian count " << n);
    for (size_t i = 0; i < n; ++i) {
      hi[i] += v.sum_phi_hi[i];
      lo[i] += v.sum_phi_lo[i];
      area[i] += options.footprint_normalization ? v.footprint[i] : 1.0;
    }
  }
  ImportanceScores out;
  out.num_views = static_cast<int>(views.size());
  out.importance.assign(n, 0.f);
  out.redundancy.assign(n, 0.f);
  if (n == 0) return out;
  std::vector<double> red(n);
  for (size_t i = 0; i < n; ++i) {
    const double inv_area = 1.0 / (area[i] + kRangeFloor);
    out.importance[i] = static_cast<float>(100.0 * Clip01(hi[i] * inv_area));
    red[i] = Clip01(lo[i] * inv_area);
  }
  const auto [mn, mx] = std::minmax_element(red.begin(), red.end());
  const double low = *mn, inv_range = 1.0 / std::max(*mx - *mn, kRangeFloor);
  for (size_t i = 0; i < n; ++i) out.redundancy[i] = static_cast<float>((red[i] - low) * inv_range);
  return out;
}

}  // namespace salientgs
