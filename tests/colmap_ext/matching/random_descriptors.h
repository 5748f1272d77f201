// SIFT-like random descriptors for the matching tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "colmap_ext/io/features.h"

namespace salientgs {
namespace testing {

// Non-negative rows of unit length scaled to 512 and truncated to uint8, as
// COLMAP stores SIFT.
inline FeatureDescriptors RandomSiftDescriptors(int rows, std::mt19937* rng) {
  std::gamma_distribution<float> value(0.6f, 1.0f);
  FeatureDescriptors d(rows, 128);
  for (int i = 0; i < rows; ++i) {
    float v[128], norm = 0;
    for (float& x : v) norm += (x = value(*rng)) * x;
    for (int k = 0; k < 128; ++k) d(i, k) = static_cast<uint8_t>(std::min(255.f, 512.f * v[k] / std::sqrt(norm)));
  }
  return d;
}

// A copy of `row` with every value moved by up to +-amplitude.
inline void PerturbRow(const uint8_t* row, int amplitude, std::mt19937* rng, uint8_t* out) {
  std::uniform_int_distribution<int> noise(-amplitude, amplitude);
  for (int k = 0; k < 128; ++k) out[k] = static_cast<uint8_t>(std::clamp(int(row[k]) + noise(*rng), 0, 255));
}

}  // namespace testing
}  // namespace salientgs
