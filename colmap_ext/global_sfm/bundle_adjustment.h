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

#include "colmap_ext/io/reconstruction.h"
#include "colmap_ext/util/enum_names.h"

namespace salientgs {

// Robust loss on the pixel residual; kTrivial is the plain square.
enum class BundleAdjustmentLoss { kCauchy, kHuber, kTrivial };
inline const auto& EnumNames(BundleAdjustmentLoss) {
  static constexpr EnumName<BundleAdjustmentLoss> kNames[] = {
      {BundleAdjustmentLoss::kCauchy, "cauchy"}, {BundleAdjustmentLoss::kHuber, "huber"},
      {BundleAdjustmentLoss::kTrivial, "trivial"}};
  return kNames;
}

// Whether the principal point is refined (BundleAdjustmentOptions::principal_point).
enum class PrincipalPointMode { kAuto, kFixed, kRefine };
inline const auto& EnumNames(PrincipalPointMode) {
  static constexpr EnumName<PrincipalPointMode> kNames[] = {
      {PrincipalPointMode::kAuto, "auto"}, {PrincipalPointMode::kFixed, "fixed"}, {PrincipalPointMode::kRefine, "refine"}};
  return kNames;
}

// Linear solver of the reduced camera system (BundleAdjustmentOptions::linear_solver).
enum class BundleAdjustmentLinearSolver { kAuto, kDenseSchur, kSparseSchur, kIterativeSchur };
inline const auto& EnumNames(BundleAdjustmentLinearSolver) {
  static constexpr EnumName<BundleAdjustmentLinearSolver> kNames[] = {
      {BundleAdjustmentLinearSolver::kAuto, "auto"},
      {BundleAdjustmentLinearSolver::kDenseSchur, "dense_schur"},
      {BundleAdjustmentLinearSolver::kSparseSchur, "sparse_schur"},
      {BundleAdjustmentLinearSolver::kIterativeSchur, "iterative_schur"}};
  return kNames;
}

// Preconditioner of iterative_schur (BundleAdjustmentOptions::preconditioner).
enum class BundleAdjustmentPreconditioner { kSchurJacobi, kJacobi };
inline const auto& EnumNames(BundleAdjustmentPreconditioner) {
  static constexpr EnumName<BundleAdjustmentPreconditioner> kNames[] = {
      {BundleAdjustmentPreconditioner::kSchurJacobi, "schur_jacobi"}, {BundleAdjustmentPreconditioner::kJacobi, "jacobi"}};
  return kNames;
}

struct BundleAdjustmentOptions {
  // LM iterations per solve: the start is already close, and further
  // iterations only creep along the robust loss's tail.
  int max_num_iterations = 10;
  // Robust loss on the pixel residual: cauchy, huber or trivial (squared).
  BundleAdjustmentLoss loss = BundleAdjustmentLoss::kCauchy;
  // A scale of a few pixels keeps sub-pixel Gaussian noise nearly least
  // squares while real matches' outliers are still down-weighted.
  double loss_scale = 2.0;  // pixels
  bool refine_focal_length = true;
  bool refine_extra_params = true;  // radial distortion
  bool refine_prior_focal_length = false;  // cameras with a trusted prior keep their focal
  // fixed (COLMAP's default: the DB value, usually the image centre),
  // refine, or auto: after the fixed solve converged, the solve goes on
  // with the principal point free, kept only when the likelihood-ratio statistic
  // 2 (cost_fixed - cost_free) / sigma^2 exceeds principal_point_min_statistic
  // per camera (chi-square with 2 dof per camera under the null: 18 is p = 1e-4),
  // and stopped as soon as that is decided (off-centre and centred cameras
  // lie far apart on either side of the threshold after a few iterations).
  // Neither fixed choice suits all cameras: a real camera's off-centre
  // principal point costs rotation accuracy when fixed, and a centred camera
  // loses accuracy when it is freed.
  PrincipalPointMode principal_point = PrincipalPointMode::kAuto;
  double principal_point_min_statistic = 50;
  // The auto test continues the last joint solve unless that holds more
  // observations than this, then it re-solves a point subset of this size
  // (continuing saves re-converging a subset, hence a large default).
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
  // The cheap rounds recover the accuracy of the full solve at a fraction of
  // its cost. The bound grows with the images: a large scene may start
  // farther off, and then the joint solve has to move every pose. Scenes
  // below the bound are solved whole.
  size_t max_num_observations = 100000;
  size_t max_num_observations_per_image = 300;
  int num_refinement_rounds = 3;
  // Linear solver of the reduced camera system: dense_schur,
  // sparse_schur (SuiteSparse), iterative_schur (conjugate gradients,
  // Schur-Jacobi preconditioner) or auto: dense up to
  // max_num_images_direct_solver images (the shared intrinsics couple all
  // cameras), iterative beyond. Dense is the fastest on small scenes; on
  // large ones the direct solvers' explicit Schur complement (the squared
  // track length per point) makes conjugate gradients much cheaper.
  BundleAdjustmentLinearSolver linear_solver = BundleAdjustmentLinearSolver::kAuto;
  int max_num_images_direct_solver = 150;
  // Preconditioner of iterative_schur: schur_jacobi (block diagonal of the
  // Schur complement) or jacobi (of the camera blocks of J^T J: no
  // elimination). Jacobi saves time on some scenes but makes less progress
  // per iteration on others, so schur_jacobi stays the default.
  BundleAdjustmentPreconditioner preconditioner = BundleAdjustmentPreconditioner::kSchurJacobi;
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
  double principal_point_statistic = 0;  // the auto test's statistic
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
