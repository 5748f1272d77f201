// Stage 3: relative rotations by decomposing the calibrated E (or H) of each
// pair, choosing the candidate with most supporting inliers (cheirality and a
// small unit-sphere epipolar error; first_order_sfm.md section 4).
#pragma once

#include <vector>

#include "colmap_ext/global_sfm/geometry.h"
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

  // Calibrated refinement of the chosen pose (5 degrees of freedom,
  // Levenberg-Marquardt on the Cauchy loss of the Sampson distances, on at most
  // refine_max_num_matches evenly strided matches). A fundamental matrix fitted
  // with 7 degrees of freedom is ill-conditioned when the matches nearly fit a
  // homography (short baselines, compact objects seen from afar: orbit
  // captures), and decomposing a homography fitted to a non-planar scene gives
  // a wrong rotation; with the intrinsics known the 5-dof pose is well posed.
  // The refined pose is kept when it scores at least as well (PoseScore: the
  // capped robust cost, matches behind a camera at the cap).
  bool refine = true;
  int refine_num_iterations = 30;
  int refine_max_num_matches = 300;
  double refine_loss_scale = 1.0;  // pixels: Cauchy scale on the Sampson distance
  double refine_max_error = 4.0;   // pixels: a match farther counts as an outlier in the score
  // Pairs whose chosen pose is supported by less than this fraction of their
  // matches are also refined from the candidates of the other two-view model
  // (E of a re-fitted F for homography pairs, H for epipolar pairs) and from
  // their other decompositions; the best supported result replaces the pose.
  double replace_min_support_fraction = 0.7;

  bool Check() const;
};

struct RelativePoseSummary {
  int num_pairs = 0;
  int num_valid = 0;
  int num_refined = 0;   // the refinement gained supporters
  int num_replaced = 0;  // a start from another model's candidates won
};

// Unit bearings of every keypoint of every image (undistorted, current focal).
std::vector<std::vector<Eigen::Vector3d>> ComputeBearings(const ViewGraph& graph);

// Sets pair.rotation / translation / num_inliers / match_errors / valid_rotation.
void EstimateRelativePoses(const RelativePoseOptions& options,
                           const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph,
                           RelativePoseSummary* summary = nullptr);

// Robust Levenberg-Marquardt refinement of a calibrated relative pose (x2 ~ R x1 + t,
// |t| = 1) on unit bearings: Cauchy loss at loss_scale on the Sampson distance on
// the normalised image plane (z = 1; bearings at or behind it are ignored).
// Exposed for tests.
RelativePoseCandidate RefineRelativePose(const RelativePoseCandidate& start, const std::vector<Eigen::Vector3d>& x1,
                                         const std::vector<Eigen::Vector3d>& x2, double loss_scale,
                                         int num_iterations);

}  // namespace salientgs
