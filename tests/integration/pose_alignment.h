// Compares estimated poses with ground truth after a similarity (Sim3)
// alignment of the camera centres (Umeyama), as glomap's tests do.
#pragma once

#include <cstddef>

#include "colmap_ext/io/reconstruction.h"

namespace salientgs {
namespace testing {

struct PoseComparison {
  size_t num_images = 0;  // images present in both (matched by name)
  double max_rotation_error_deg = 0;
  double median_rotation_error_deg = 0;
  double max_center_error = 0;  // in ground-truth units, after alignment
};

// Throws when fewer than 3 images are common.
PoseComparison ComparePosesAfterSim3(const Reconstruction& estimate, const Reconstruction& ground_truth);

}  // namespace testing
}  // namespace salientgs
