// Stage 4: global rotations from the relative rotations (first_order_sfm.md
// section 5). Graph selection by inlier count and angle gating follow the
// reference; the optimiser differs on purpose: a maximum-spanning-tree start
// and iteratively reweighted Gauss-Newton on the smoothed geodesic (L1) loss in
// the tangent space (sparse LDLT per step, dense LLT on dense graphs), which converges in a few dozen
// solves instead of thousands of Adam steps on the 6-D parameterisation.
#pragma once

#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

struct RotationAveragingOptions {
  int max_inlier_threshold = 128;  // pairs need >= this many inliers, halved ...
  int min_inlier_threshold = 16;   // ... down to this until the graph is connected
  double max_angle_gate = 50.0;    // degrees; pairs farther from the solution are dropped
  double min_angle_gate = 10.0;
  double angle_gate_step = 10.0;
  // Smoothing of the L1 geodesic loss sqrt(theta^2 + delta^2), degrees.
  double loss_smoothing = 0.1;
  // The angle-gated rounds keep only the pairs with at least the inlier
  // threshold at which the graph first connected (false: min_inlier_threshold).
  // From a few dozen matches a narrow view's relative rotation can be degrees
  // off, more than the L1 loss absorbs when such pairs are many.
  bool gate_at_connected_inlier_threshold = false;
  int max_num_iterations = 50;     // Gauss-Newton steps per gate
  // Each image keeps its pairs with most inliers, at most this many (0 = all).
  int max_num_pairs_per_image = 50;
  double convergence_threshold = 1e-7;  // radians, largest update of the final solve
  // The solves before the last pair selection only decide which pairs pass the
  // next angle gate (10-50 degrees): converging them as far as the final one
  // cost most of the iterations and changes nothing.
  double gate_convergence_threshold = 1e-4;
  // The Gauss-Newton normal equations are factored densely (blocked LLT) when
  // the pairs' CholeskyCoupling exceeds this fraction of the images: the
  // sparse factor then fills in anyway, and the simplicial LDLT is several
  // times slower on it; local graphs (rings of neighbours) stay sparse.
  double min_dense_coupling_fraction = 0.2;

  bool Check() const;
};

struct RotationAveragingSummary {
  int inlier_threshold = 0;
  int num_pairs_used = 0;
  int num_images_dropped = 0;
  int num_iterations = 0;
  int num_final_iterations = 0;  // of the last solve, on the final pairs
  double final_gate = 0;
};

// Sets image.rotation of registered images; unregisters images outside the
// largest component. Returns false when fewer than two images remain.
bool AverageRotations(const RotationAveragingOptions& options, ViewGraph* graph,
                      RotationAveragingSummary* summary);

}  // namespace salientgs
