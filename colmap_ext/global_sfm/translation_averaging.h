// Stage 7: camera centres from the relative translation directions
// (first_order_sfm.md section 8). Several random starts as the reference, but
// each start is a Ceres Levenberg-Marquardt solve of the bilinear BATA form
// u_12 - s_12 (c_2 - c_1) (s_12 > 0 a per-pair scale, robust loss), which is
// far better conditioned from random starts than normalised differences; the
// start with the lowest robust cost wins, and a final solve runs without the
// pairs whose direction error exceeds max_angle_error.
#pragma once

#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

struct TranslationAveragingOptions {
  int num_random_starts = 3;
  // Each image keeps its pairs with most inlier matches, at most this many (0 = all).
  int max_num_pairs_per_image = 30;
  double loss_scale = 0.1;        // Huber scale on the unit-direction residual
  int max_num_iterations = 200;   // per Ceres solve
  // Relative cost change at which a solve stops: the random starts only pick
  // the basin (and the start of the final solve), the final solve converges.
  double start_function_tolerance = 1e-6;
  double function_tolerance = 1e-9;
  double max_angle_error = 20.0;  // degrees; pairs beyond are dropped before the final solve
  // Each solve factorises the centres' Schur complement (sparse Cholesky) up to this many
  // images and uses conjugate gradients beyond: on a survey's grid-like view graph the
  // factorisation's fill-in grows faster than the images, an iteration of CG linearly.
  int max_num_images_direct_solver = 300;
  int seed = 0;
  int num_threads = -1;  // -1 = all OpenMP threads

  bool Check() const;
};

struct TranslationAveragingSummary {
  int best_start = -1;
  double best_cost = 0;
  int num_pairs_used = 0;
  int num_pairs_dropped = 0;
  int num_images_dropped = 0;
  int num_iterations = 0;  // LM iterations of all solves
};

// Sets image.center of registered images (uses pairs with valid_translation).
// Returns false when there is nothing to solve.
bool AverageTranslations(const TranslationAveragingOptions& options, ViewGraph* graph,
                         TranslationAveragingSummary* summary);

}  // namespace salientgs
