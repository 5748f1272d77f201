// Point colours for the written model: the mean colour of each point's
// observations, read from the images (so gs_train's initial Gaussians start
// with the scene's colours, as after `colmap mapper`).
#pragma once

#include <string>

#include "colmap_ext/io/reconstruction.h"

namespace salientgs {

// Images that cannot be read are skipped with a warning (their points keep
// the colours of the other observations, or grey).
void AssignPointColors(const std::string& image_path, Reconstruction* reconstruction);

}  // namespace salientgs
