// The standard 3DGS PLY (gaussian_splatting.md §12): binary little-endian, one
// `vertex` element, float properties x y z nx ny nz f_dc_0..2 f_rest_0..(3K-4)
// opacity scale_0..2 rot_0..3 (62 for SH degree 3), pre-activation values,
// f_rest channel-major. Loads in SIBR, SuperSplat, gsplat's viewer, ...
#pragma once

#include <string>

#include "gs_trainer/render/backend.h"

namespace salientgs {

// Written atomically.
void WriteGaussianPly(const std::string& path, const GaussianParams& params);
// Reads the layout above (properties looked up by name, so files without
// nx/ny/nz also load). Throws salientgs::Error naming the file and the problem.
GaussianParams ReadGaussianPly(const std::string& path);

}  // namespace salientgs
