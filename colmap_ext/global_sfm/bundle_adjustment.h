// Stage 10 (beyond the reference, which has no bundle adjustment): a final
// bundle adjustment of the written model on the reprojection error in pixels,
// under the exact COLMAP camera model that is written (SIMPLE_PINHOLE,
// SIMPLE_RADIAL or RADIAL). The epipolar stages leave a rotation error about
// twice COLMAP's (they minimise a structureless algebraic error under the
// division model); a few Levenberg-Marquardt iterations from their already
// good start close that gap. Poses, points and the focal + radial parameters
// of each camera (shared by its images) are refined with a robust loss; the
// principal point only when the data demand it (see principal_point).
// Observations beyond max_reprojection_error are then removed and the problem
// solved once more.
#pragma once

#include <string>

#include "colmap_ext/io/reconstruction.h"

namespace salientgs {

struct BundleAdjustmentOptions {
  // LM iterations per solve (the start is already close). Measured: 50 gain
  // nothing on Strecha (AUC@1 fountain 91.0 either way), whose robust-loss
  // tail lowers the cost by ~0.05 % an iteration for 20 more iterations.
  int max_num_iterations = 10;
  // Robust loss on the pixel residual: "cauchy", "huber" or "trivial" (squared).
  std::string loss = "cauchy";
  // Measured: Cauchy at 2 px keeps synthetic Gaussian noise (0.5 px) nearly
  // least squares (rotation error 0.0103 deg at N = 80; 1 px: 0.0106) and is
  // robust on Strecha (AUC@1 91.0-92.8; least squares: 79.6-91.7).
  double loss_scale = 2.0;  // pixels
  bool refine_focal_length = true;
  bool refine_extra_params = true;  // radial distortion
  bool refine_prior_focal_length = false;  // cameras with a trusted prior keep their focal
  // "fixed" (COLMAP's default: the DB value, usually the image centre),
  // "refine", or "auto": after the fixed solve converged, the solve goes on
  // with the principal point free, kept only when the likelihood-ratio statistic
  // 2 (cost_fixed - cost_free) / sigma^2 exceeds principal_point_min_statistic
  // per camera (chi-square with 2 dof per camera under the null: 18 is p = 1e-4),
  // and stopped as soon as that is decided (measured after 2 iterations:
  // Strecha 165-950, synthetic 0.5-2.3).
  // Measured: Strecha's principal points are ~8 px off centre, which alone
  // costs ~0.3 deg of rotation; a centred synthetic camera loses accuracy when
  // it is freed.
  std::string principal_point = "auto";
  double principal_point_min_statistic = 50;
  // The "auto" test continues the last joint solve unless that holds more
  // observations than this, then it re-solves a point subset of this size
  // (the default, max_num_observations, always continues: measured on
  // synth300, that saves re-converging a 100k subset, ~1 s).
  size_t principal_point_test_observations = 300000;
  // After the first solve observations with a larger error (or behind their
  // camera) are removed, points left with fewer than two go, and a second solve runs.
  double max_reprojection_error = 4.0;  // pixels; 0 = no filtering, one solve
  // Cost bound for large scenes: when the model holds more observations than
  // max(max_num_observations, max_num_observations_per_image x images), only a
  // deterministic subset of the points (strided, about that many observations)
  // enters the joint solve. The other points are then refined with the cameras
  // fixed, and num_refinement_rounds rounds refine every pose alone (points and
  // intrinsics fixed) and then every point alone, so that the poses still use
  // all observations (the subset alone loses accuracy as 1/sqrt(observations)).
  // Measured on a 2-core VM (BA wall time, load ~1):
  // synth300 (890k) all in the solve: 10.2 s, rotation error 0.00456 deg;
  // 300k, no rounds: 0.00846 deg; 300k, 3 rounds of one Gauss-Newton step
  // per block: 5.5 s, 0.00455 deg (the rounds ~0.6 s; 1 round: 0.00459).
  // On today's synth300 database (pre-BA 0.009 deg) 300k / 150k / 100k give
  // 0.00477 / 0.00470 / 0.00474 deg (BA CPU 5.4 / 4.5 / 3.7 s, jacobi), but
  // synth1000 (5.8M, 1000 images, pre-BA 0.28 deg: the joint solve has to
  // move every pose) needs its 300k: 0.0058 deg, 100k: 0.0094. Hence a bound
  // that grows with the images.
  // Scenes below the bound (synth80, Strecha) are unchanged.
  size_t max_num_observations = 100000;
  size_t max_num_observations_per_image = 300;
  int num_refinement_rounds = 3;
  // Linear solver of the reduced camera system: "dense_schur",
  // "sparse_schur" (SuiteSparse), "iterative_schur" (conjugate gradients,
  // Schur-Jacobi preconditioner) or "auto": dense up to
  // max_num_images_direct_solver images (the shared intrinsics couple all
  // cameras), iterative beyond. Measured on a loaded 2-core VM, analytic
  // Jacobians: synth80 (71k observations) solve of 4 iterations dense 0.53 s,
  // iterative 0.57 s, sparse 0.77 s; synth300 (890k, tracks of 30) linear
  // solver per iteration iterative 0.7 s, sparse 6.5 s, dense 7.5 s (the
  // explicit Schur complement costs the squared track length per point);
  // synth1000 (1.5M in the solve, a ring of 40 neighbours, tracks of 13) whole
  // iteration iterative 5-8 s (30-70 CG steps), sparse 15-22 s.
  std::string linear_solver = "auto";
  int max_num_images_direct_solver = 150;
  // Preconditioner of iterative_schur: "schur_jacobi" (block diagonal of the
  // Schur complement) or "jacobi" (of the camera blocks of J^T J: no
  // elimination). Measured under load: synth300 jacobi 20-30 % less CPU
  // time in the BA; synth1000 equal per iteration, slightly less progress.
  std::string preconditioner = "schur_jacobi";
  double function_tolerance = 1e-6;
  int num_threads = -1;  // -1 = all OpenMP threads

  bool Check() const;
};

struct BundleAdjustmentSummary {
  size_t num_points = 0;              // points in the final model
  size_t num_points_in_solve = 0;     // of them in the joint solve (the rest refined alone)
  size_t num_observations = 0;        // final observations
  size_t num_filtered_observations = 0;
  size_t num_deleted_points = 0;
  int num_solves = 0;
  bool principal_point_refined = false;
  double principal_point_statistic = 0;  // the "auto" test's statistic
  int num_iterations = 0;
  double initial_mean_error = 0;  // pixels, before any change
  double final_mean_error = 0;
  double seconds = 0;
};

// Refines the model in place. Throws salientgs::Error for unsupported camera
// models or invalid options; leaves the model unchanged when it has no points.
void RunBundleAdjustment(const BundleAdjustmentOptions& options, Reconstruction* reconstruction,
                         BundleAdjustmentSummary* summary = nullptr);

// The pixel residual of one observation (exposed for tests): projection of the
// world point by the pose (quaternion w, x, y, z and translation of cam_from_world)
// and the camera model's parameters. Returns false for an unsupported model.
bool BundleAdjustmentResidual(const Camera& camera, const Rigid3d& cam_from_world, const Eigen::Vector3d& xyz,
                              const Eigen::Vector2d& observed, Eigen::Vector2d* residual);

}  // namespace salientgs
