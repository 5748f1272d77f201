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

#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

struct EpipolarAdjustmentOptions {
  // W rebuilds per round (reference: 3). One would halve the solves and is as
  // good up to 300 images (synth300 pre-BA 0.0082 vs 0.0091 deg), but at 1000
  // images the reweighting matters (0.279 -> 0.317 deg, more LM iterations do
  // not recover it).
  int num_irls_steps = 2;
  // One round per threshold plus a final one; after round r the active matches
  // are the stage-6 inliers with error < prune_thresholds[r].
  // (reference: 0.01, 0.0075, 0.005 with 3 IRLS steps per round)
  std::vector<double> prune_thresholds{0.01, 0.005};
  double irls_epsilon = 1e-4;  // w = 1 / (|e| + epsilon)
  // The last round (after the final pruning) minimises plain squared errors.
  // Off: measured on Strecha it lowers AUC@1 (entry-P10 61.6 -> 37.7; the
  // pruned set still holds outliers), on synthetic data it barely helps.
  bool final_round_least_squares = false;
  bool refine_focal_length = true;
  // Groups with a trusted prior keep their focal (unless use_prior is off upstream).
  bool refine_prior_focal_length = false;
  int max_num_iterations = 6;  // LM iterations per IRLS step
  // Relative cost change at which an LM solve stops: the rounds before the
  // last only set the weights and the pruned match set, the last one converges.
  // Measured (loose / 1e-10 everywhere): synth300 26 / 42 LM iterations (EA
  // solves 1.1 / 1.8 s CPU), rotation error 0.004745 either way; synth80 and
  // fountain-P11 (AUC@1 90.17) unchanged; synth1000 0.0053 / 0.0058 deg (its
  // BA result moves by ~10 % with any change of the pre-BA model). Loose in
  // every round too: synth300 16 iterations, synth1000 0.0064 deg.
  double function_tolerance = 1e-10;
  double pruning_round_function_tolerance = 1e-5;
  // Each image keeps its pairs with the most inliers, at most this many
  // (0 = all, the reference): the loss is already well determined by a few
  // dozen pairs per image, and the cost is linear in the pairs.
  int max_num_pairs_per_image = 20;
  // The normal equations are solved by sparse Cholesky unless the images are
  // more than this many, or their coupling (CholeskyCoupling, view_graph.h) exceeds
  // max_direct_solver_coupling; then iteratively (CGNR). Graph density decides,
  // not the image count: synth300's pairs couple all images and fill the
  // factorisation in (CGNR: EA solves 2.9 -> 1.3 s, same result), while CGNR is
  // 2.5x slower on synth1000's local graph and slower on synth80 (0.52 -> 0.70 s).
  int max_num_images_direct_solver = 1000;
  // Measured coupling: synth80 33 and synth1000 48 (direct faster), synth300 102.
  double max_direct_solver_coupling = 70;
  int num_threads = -1;
  // Where the per-pair W builds and pruning run: "auto", "cpu" or "cuda" (pair_reductions.h).
  std::string device = "auto";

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
