// Stage 8: structureless epipolar adjustment (first_order_sfm.md section 9).
// Per active pair the IRLS-weighted epipolar errors of all its matches collapse
// into one 9x9 form W = sum_k w_k a_k a_k^T (a_k = vec(x2 x1^T)), so the loss
// f^T W f of the normalised F = D_2 [t_12]x R_12 D_1 / |.| costs O(81) per pair
// whatever the number of matches. We factor W = B^T B and hand the 9 residuals
// B f per pair to Ceres' Levenberg-Marquardt (rotations, centres, a focal scale
// per camera group) instead of the reference's thousands of Adam steps; the
// IRLS rebuilds and the pruning schedule are the reference's.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/global_sfm/sfm_device.h"
#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

struct EpipolarAdjustmentOptions {
  // W rebuilds per round (reference: 3). One would halve the solves and is as
  // good on moderate scenes, but on large ones the reweighting matters (more
  // LM iterations do not make up for it).
  int num_irls_steps = 2;
  // One round per threshold plus a final one; after round r the active matches
  // are the stage-6 inliers with error < prune_thresholds[r].
  // (reference: 0.01, 0.0075, 0.005 with 3 IRLS steps per round)
  std::vector<double> prune_thresholds{0.01, 0.005};
  double irls_epsilon = 1e-4;  // w = 1 / (|e| + epsilon)
  // The last round (after the final pruning) minimises plain squared errors.
  // Off: on real photos the pruned set still holds outliers, which squared
  // errors let pull the poses; on synthetic data it barely helps.
  bool final_round_least_squares = false;
  bool refine_focal_length = true;
  // Groups with a trusted prior keep their focal (unless use_prior is off upstream).
  bool refine_prior_focal_length = false;
  int max_num_iterations = 6;  // LM iterations per IRLS step
  // Relative cost change at which an LM solve stops: the rounds before the
  // last only set the weights and the pruned match set, the last one converges.
  // A loose tolerance before the last round saves iterations and leaves the
  // result unchanged within noise; a loose last round costs accuracy.
  double function_tolerance = 1e-10;
  double pruning_round_function_tolerance = 1e-5;
  // Each image keeps its pairs with the most inliers, at most this many
  // (0 = all, the reference): the loss is already well determined by a few
  // dozen pairs per image, and the cost is linear in the pairs.
  int max_num_pairs_per_image = 20;
  // The normal equations are solved by sparse Cholesky unless the images are
  // more than this many, or their coupling (CholeskyCoupling, view_graph.h) exceeds
  // max_direct_solver_coupling; then iteratively (CGNR). Graph density decides,
  // not the image count: pairs that couple all images fill the factorisation
  // in, and CGNR is faster there, while on local or small graphs the sparse
  // Cholesky is.
  int max_num_images_direct_solver = 1000;
  // Set between the couplings of local graphs (direct faster) and of graphs
  // that couple all images (CGNR faster).
  double max_direct_solver_coupling = 70;
  int num_threads = -1;
  // Where the per-pair W builds and pruning run: auto, cpu or cuda (sfm_device.h).
  SfmDevice device = SfmDevice::kAuto;

  bool Check() const;
};

struct EpipolarAdjustmentSummary {
  int num_pairs = 0;
  size_t num_active_matches = 0;
  int num_lm_iterations = 0;
  double initial_cost = 0;
  double final_cost = 0;
  double build_seconds = 0;
  double solve_seconds = 0;
  bool used_cuda = false;
  double coupling = 0;  // CholeskyCoupling of the pair graph
  bool used_direct_solver = true;
};

// Refines rotations, centres and focal lengths of the registered images over
// the pairs with valid_translation; narrows match_active to the final inliers.
void RunEpipolarAdjustment(const EpipolarAdjustmentOptions& options,
                           const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph,
                           EpipolarAdjustmentSummary* summary);

}  // namespace salientgs
