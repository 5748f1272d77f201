// The counter-based normal generator of the SGLD noise (docs/design/backend.md):
// the CUDA backend computes the same numbers, so noisy steps stay comparable.
#pragma once

#include <cmath>
#include <cstdint>

namespace salientgs {
namespace cpu {

inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Standard normal for (seed, counter, gaussian i, axis).
inline float NoiseNormal(uint64_t seed, uint64_t counter, uint64_t i, int axis) {
  const uint64_t h = SplitMix64(SplitMix64(seed ^ SplitMix64(counter)) + 3 * i + axis);
  const float u1 = (static_cast<float>(h >> 40) + 0.5f) * (1.0f / 16777216.0f);
  const float u2 = (static_cast<float>(h & 0xFFFFFFull) + 0.5f) * (1.0f / 16777216.0f);
  return std::sqrt(-2.0f * std::log(u1)) * std::cos(6.2831853071795864769f * u2);
}

}  // namespace cpu
}  // namespace salientgs
