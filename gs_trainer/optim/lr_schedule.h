// Learning-rate schedules (gaussian_splatting.md §8).
#pragma once

#include <algorithm>
#include <cmath>

namespace salientgs {

// Log-linear decay from lr_init at step 0 to lr_final at max_steps (3DGS's
// expon_lr_func without delay; equal to gsplat's ExponentialLR).
inline double ExponentialDecayLr(double lr_init, double lr_final, int step, int max_steps) {
  const double u = std::min(1.0, std::max(0.0, static_cast<double>(step) / std::max(1, max_steps)));
  return std::exp((1.0 - u) * std::log(lr_init) + u * std::log(lr_final));
}

}  // namespace salientgs
