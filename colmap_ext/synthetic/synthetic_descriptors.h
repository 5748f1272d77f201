// SIFT-like descriptors for database-level synthetic scenes: every 3D point
// has a random RootSIFT-like "appearance" and each observation is a noisy copy
// of it, so descriptor matching and retrieval (Fisher vectors) behave as on
// real data: images that share points have similar descriptor sets.
#pragma once

#include <cstdint>
#include <vector>

#include "colmap_ext/io/features.h"

namespace salientgs {

// point_of_keypoint[i][k] = the 3D point seen by keypoint k of image i.
// Rows are uint8 with L2 norm ~512, as COLMAP's l1_root SIFT.
std::vector<FeatureDescriptors> SynthesizeDescriptors(
    int seed, size_t num_points, const std::vector<std::vector<uint32_t>>& point_of_keypoint,
    double relative_noise = 0.15);

}  // namespace salientgs
