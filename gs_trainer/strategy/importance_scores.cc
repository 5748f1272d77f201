#include "gs_trainer/strategy/importance_scores.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/util/logging.h"

namespace salientgs {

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
  std::vector<float> m(error.size(), 0.f);
  if (!(q_h > q_l)) return m;
  const double inv = 1.0 / (q_h - q_l);
  for (size_t p = 0; p < error.size(); ++p)
    m[p] = static_cast<float>(std::min(1.0, std::max(0.0, (error[p] - q_l) * inv)));
  return m;
}

PixelWeightMaps ComputePixelWeightMaps(const std::vector<float>& normalized_error,
                                       const ImportanceOptions& options) {
  PixelWeightMaps out;
  out.tau_hi = Quantile(normalized_error, options.tau_hi_quantile);
  out.tau_lo = Quantile(normalized_error, options.tau_lo_quantile);
  const size_t n = normalized_error.size();
  out.phi_hi.assign(n, 0.f);
  out.phi_lo.assign(n, 0.f);
  const bool has_hi = out.tau_hi < 1.0, has_lo = out.tau_lo > 0.0;
  for (size_t p = 0; p < n; ++p) {
    const double m = normalized_error[p];
    if (has_hi) out.phi_hi[p] = static_cast<float>(std::max(0.0, m - out.tau_hi) / (1.0 - out.tau_hi));
    if (has_lo) out.phi_lo[p] = static_cast<float>(std::max(0.0, out.tau_lo - m) / out.tau_lo);
  }
  return out;
}

void ViewAccumulation::Resize(size_t n) {
  sum_w_phi_hi.assign(n, 0.0);
  sum_w_phi_lo.assign(n, 0.0);
  sum_w.assign(n, 0.0);
  footprint.assign(n, 0.0);
}

ImportanceScores ComputeImportanceScores(const std::vector<ViewAccumulation>& views,
                                         const ImportanceOptions& options) {
  THROW_CHECK_MSG(!views.empty(), "importance scores need at least one view");
  const size_t n = views[0].Size();
  std::vector<double> imp(n, 0.0), red(n, 0.0);
  for (const ViewAccumulation& v : views) {
    THROW_CHECK_MSG(v.Size() == n && v.sum_w_phi_hi.size() == n && v.sum_w_phi_lo.size() == n &&
                        v.footprint.size() == n,
                    "view accumulations disagree on the Gaussian count " << n);
    for (size_t i = 0; i < n; ++i) {
      if (!(v.sum_w[i] > 0)) continue;  // not seen: contributes 0
      double hi = v.sum_w_phi_hi[i], lo = v.sum_w_phi_lo[i];
      if (options.footprint_normalization) {
        THROW_CHECK_MSG(v.footprint[i] > 0, "Gaussian " << i << " has blend weight but no footprint");
        hi /= v.footprint[i];
        lo /= v.footprint[i];
      }
      imp[i] += hi;
      red[i] += lo;
    }
  }
  const double k = static_cast<double>(views.size());
  ImportanceScores out;
  out.num_views = static_cast<int>(views.size());
  out.importance.resize(n);
  out.redundancy.assign(n, 0.f);
  for (size_t i = 0; i < n; ++i) out.importance[i] = static_cast<float>(100.0 * imp[i] / k);
  if (n == 0) return out;
  // Min-max over the Gaussians (the 1/K factor cancels).
  const auto [mn, mx] = std::minmax_element(red.begin(), red.end());
  const double lo = *mn, range = *mx - *mn;
  if (range > 0)
    for (size_t i = 0; i < n; ++i) out.redundancy[i] = static_cast<float>((red[i] - lo) / range);
  return out;
}

}  // namespace salientgs
