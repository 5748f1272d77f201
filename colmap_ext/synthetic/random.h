// Seeded random streams for the synthetic generators. Each purpose (scene,
// image i, pair (i, j), ...) gets its own stream derived from (seed, tag,
// index), so results do not depend on thread scheduling or on the order in
// which parts are generated.
#pragma once

#include <cstdint>
#include <random>

namespace salientgs {

inline std::mt19937_64 RandomSubStream(int seed, uint64_t tag, uint64_t index) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(tag), static_cast<uint32_t>(index),
                    static_cast<uint32_t>(index >> 32)};
  return std::mt19937_64(seq);
}

}  // namespace salientgs
