// Stage 1: the verified view graph from a COLMAP 3.8 database, and the camera
// groups (first_order_sfm.md section 2).
#pragma once

#include <string>

#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

struct ViewGraphReadOptions {
  // Pairs with fewer verified inliers are dropped (reference: 8).
  int min_num_inliers = 8;
  // Homography-only pairs (configs 4, 5, 6) are used (their R feeds rotation
  // averaging, their matches feed tracks); false drops them.
  bool use_homography_pairs = true;
  // Images of one DB camera in different sub-folders get separate intrinsics.
  bool group_by_folder = true;

  bool Check() const;
};

struct ViewGraphReadSummary {
  int num_images = 0;
  int num_images_without_keypoints = 0;
  int num_pairs_read = 0;
  int num_pairs_epipolar = 0;
  int num_pairs_homography = 0;
  int num_pairs_skipped_config = 0;     // configs 0, 1, 7
  int num_pairs_skipped_inliers = 0;    // rows < min_num_inliers
  int num_pairs_skipped_camera = 0;     // an image without keypoints
  size_t num_matches = 0;
};

// Throws salientgs::Error for an unreadable database or unsupported camera model.
ViewGraph ReadViewGraph(const std::string& database_path, const ViewGraphReadOptions& options,
                        ViewGraphReadSummary* summary);

}  // namespace salientgs
