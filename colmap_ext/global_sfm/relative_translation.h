// Stage 6: relative translation directions with the global rotations fixed
// (first_order_sfm.md section 7). The reference votes over a Fibonacci lattice
// (7 x 512 candidates per point pair, its CPU bottleneck).
// With R fixed every match gives one linear constraint
// t . m_k = 0, m_k = R_12 x1 x x2, so t is the smallest eigenvector of a 3x3
// sum; IRLS on |t . m_k| minimises exactly the reference's L1 epipolar error.
// The masks, the support rule, the sign vote and the degree pruning follow the
// reference; a connectivity check is added (section 13 item 4).
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/global_sfm/sfm_device.h"
#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

struct RelativeTranslationOptions {
  double max_epipolar_error = 0.01;  // unit-sphere error of an inlier
  double min_ray_angle = 2.0;        // degrees: smaller parallax neither votes nor supports
  int min_num_inliers = 8;           // supporters of a valid pair (reference: 4)
  int min_degree = 2;                // images with fewer valid pairs are dropped
  int num_irls_iterations = 8;
  // The direction is fitted on at most this many (evenly strided) matches of a
  // pair; the masks and the support use all of them.
  int max_num_fit_matches = 1000;
  // Only each image's pairs with the most active (track) matches get a
  // translation, at most this many (0 = all): translation averaging keeps 30
  // per image and epipolar adjustment 20 (ranked again after this stage), so
  // the other pairs of a dense graph would be estimated for nothing.
  int max_num_pairs_per_image = 40;
  // An image with fewer valid pairs among its strongest gets all its other
  // pairs estimated too (a fallback for weakly connected images).
  int min_num_valid_pairs_per_image = 10;
  // Where the per-pair reductions run: auto, cpu or cuda (sfm_device.h).
  SfmDevice device = SfmDevice::kAuto;

  bool Check() const;
};

struct RelativeTranslationSummary {
  int num_supported_pairs = 0;  // with enough supporting matches, before the degree pruning
  int num_valid_pairs = 0;
  int num_images_dropped = 0;
  int num_fallback_pairs = 0;  // estimated for images with too few valid strongest pairs
};

// Uses pair.match_active (tracks) and the images' rotations; sets
// pair.translation, valid_translation and narrows match_active to the inliers.
void EstimateRelativeTranslations(const RelativeTranslationOptions& options,
                                  const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph,
                                  RelativeTranslationSummary* summary);

}  // namespace salientgs
