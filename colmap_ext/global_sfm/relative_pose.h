// Stage 3: relative rotations by decomposing the calibrated E (or H) of each
// pair, choosing the candidate with most supporting inliers (cheirality and a
// small unit-sphere epipolar error; first_order_sfm.md section 4). An epipolar pair whose
// essential matrix leaves too few supporters (the F of a near-planar scene is poorly determined)
// is decided by a homography of its matches instead.
#pragma once

#include <vector>

#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

struct RelativePoseOptions {
  double max_epipolar_error = 0.01;  // unit-sphere error of a supporter
  // A pair needs this many supporters for rotation averaging.
  int min_num_inliers = 16;
  // Matches (evenly strided) on which the decomposition candidate is chosen:
  // the candidates differ grossly (cheirality), a hundred matches tell them
  // apart and the support is then counted on all matches once.
  int max_num_selection_matches = 100;

  bool Check() const;
};

// Unit bearings of every keypoint of every image (undistorted, current focal).
std::vector<std::vector<Eigen::Vector3d>> ComputeBearings(const ViewGraph& graph);

// Sets pair.rotation / translation / num_inliers / match_errors / valid_rotation.
void EstimateRelativePoses(const RelativePoseOptions& options,
                           const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph);

}  // namespace salientgs
