// Stage 9b: registers the images that the global stages left out (no pair with
// a usable relative rotation, or dropped by rotation / translation averaging)
// by resection against the triangulated points, as COLMAP's incremental mapper
// registers every next image: their matches to registered images give 2D-3D
// correspondences, P3P RANSAC gives the pose, and the inlier observations join
// the points' tracks. Bundle adjustment then refines them with the rest.
#pragma once

#include <cstddef>

#include "colmap_ext/global_sfm/view_graph.h"
#include "colmap_ext/io/reconstruction.h"

namespace salientgs {

struct ResectionOptions {
  bool enabled = true;
  // COLMAP's mapper defaults (Mapper.abs_pose_*): inliers and inlier ratio of an
  // accepted pose, and the RANSAC threshold in pixels.
  int min_num_inliers = 30;
  double min_inlier_ratio = 0.25;
  double max_error = 12.0;
  // Cauchy loss scale (pixels) of the pose refinement on the RANSAC inliers (COLMAP refines
  // absolute poses under a Cauchy loss too).
  double refinement_loss_scale = 1.0;
  // Observations added to the tracks: within this many pixels of the
  // refined pose (the triangulation's filter).
  double max_observation_error = 4.0;
  int max_num_trials = 10000;
  // Registered images can make others resectable (their observations join the
  // tracks): repeat until no image is added, at most this often.
  int max_num_rounds = 5;

  bool Check() const;
};

struct ResectionSummary {
  int num_candidates = 0;  // unregistered images with keypoints
  int num_registered = 0;
  size_t num_observations_added = 0;
};

// Candidates are graph->images with registered = false whose camera group has a
// registered image in `reconstruction` (their intrinsics are known). A
// registered image gets registered = true and its pose in the graph too.
void RegisterLeftOverImages(const ResectionOptions& options, ViewGraph* graph, Reconstruction* reconstruction,
                            ResectionSummary* summary = nullptr);

}  // namespace salientgs
