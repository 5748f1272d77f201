// Identifier types and constants of COLMAP 3.8's formats.
#pragma once

#include <cstdint>
#include <limits>

namespace salientgs {

using camera_t = uint32_t;
using image_t = uint32_t;
using point2D_t = uint32_t;
using point3D_t = uint64_t;
using image_pair_t = uint64_t;

constexpr point3D_t kInvalidPoint3DId = std::numeric_limits<point3D_t>::max();
// Image ids are < kMaxNumImages; also the multiplier of the pair id encoding.
constexpr uint64_t kMaxNumImages = 2147483647;

}  // namespace salientgs
