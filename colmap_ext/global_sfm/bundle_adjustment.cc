#include "colmap_ext/global_sfm/bundle_adjustment.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <omp.h>

#include <Eigen/Dense>

#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {

bool BundleAdjustmentOptions::Check() const {
  CHECK_OPTION_GE(max_num_iterations, 1);
  CHECK_OPTION_IMPL(loss == "cauchy" || loss == "huber" || loss == "trivial", "loss",
                    "'" << loss << "' is not one of cauchy, huber, trivial");
  CHECK_OPTION_GT(loss_scale, 0.0);
  CHECK_OPTION_IMPL(principal_point == "fixed" || principal_point == "refine" || principal_point == "auto",
                    "principal_point", "'" << principal_point << "' is not one of fixed, refine, auto");
  CHECK_OPTION_GE(principal_point_min_statistic, 0.0);
  CHECK_OPTION_GE(principal_point_test_observations, size_t(100));
  CHECK_OPTION_GE(max_reprojection_error, 0.0);
  CHECK_OPTION_GE(max_num_observations, size_t(100));
  CHECK_OPTION_GE(max_num_images_direct_solver, 2);
  CHECK_OPTION_GT(function_tolerance, 0.0);
  CHECK_OPTION_IMPL(num_threads == -1 || num_threads >= 1, "num_threads", num_threads << " must be -1 or >= 1");
  return true;
}

namespace {

// Parameter blocks of equal size (pose: angle-axis + translation; camera: the
// model's parameters padded to 6) give Ceres a static Schur structure <2, 3, 6>
// whose specialised elimination is several times faster than the dynamic one.
constexpr int kPoseSize = 6;
constexpr int kCameraSize = 6;

// Pixel residual of COLMAP's SIMPLE_PINHOLE (3 params), SIMPLE_RADIAL (4) and
// RADIAL (5): the model is told apart by its parameter count.
// A fixed principal point is a constant of the residual rather than a
// constant part of the camera block, so every camera block keeps tangent size
// 6 (unused slots have zero Jacobian columns, which the LM damping handles).
template <int kNumParams>
struct ReprojectionCost {
  ReprojectionCost(const Eigen::Vector2d& observed, const double* fixed_principal_point)
      : observed_(observed),
        fixed_pp_(fixed_principal_point != nullptr),
        pp_(fixed_pp_ ? Eigen::Vector2d(fixed_principal_point[0], fixed_principal_point[1]) : Eigen::Vector2d::Zero()) {}
  template <typename T>
  bool operator()(const T* pose, const T* xyz, const T* camera, T* residual) const {
    T p[3];
    ceres::AngleAxisRotatePoint(pose, xyz, p);
    p[0] += pose[3];
    p[1] += pose[4];
    p[2] += pose[5];
    const T u = p[0] / p[2], v = p[1] / p[2];
    T scale = T(1);
    if constexpr (kNumParams >= 4) {
      const T r2 = u * u + v * v;
      scale += camera[3] * r2;
      if constexpr (kNumParams >= 5) scale += camera[4] * r2 * r2;
    }
    const T cx = fixed_pp_ ? T(pp_(0)) : camera[1];
    const T cy = fixed_pp_ ? T(pp_(1)) : camera[2];
    residual[0] = camera[0] * u * scale + cx - T(observed_(0));
    residual[1] = camera[0] * v * scale + cy - T(observed_(1));
    return true;
  }
  Eigen::Vector2d observed_;
  bool fixed_pp_;
  Eigen::Vector2d pp_;
};

int NumModelParams(CameraModelId model) {
  switch (model) {
    case CameraModelId::kSimplePinhole: return 3;
    case CameraModelId::kSimpleRadial: return 4;
    case CameraModelId::kRadial: return 5;
    default: return 0;
  }
}

// fixed_principal_point: null = the camera block's (cx, cy) are used.
ceres::CostFunction* CreateCost(int num_params, const Eigen::Vector2d& observed,
                                const double* fixed_principal_point = nullptr) {
  const double* pp = fixed_principal_point;
  switch (num_params) {
    case 3: return new ceres::AutoDiffCostFunction<ReprojectionCost<3>, 2, kPoseSize, 3, kCameraSize>(new ReprojectionCost<3>(observed, pp));
    case 4: return new ceres::AutoDiffCostFunction<ReprojectionCost<4>, 2, kPoseSize, 3, kCameraSize>(new ReprojectionCost<4>(observed, pp));
    case 5: return new ceres::AutoDiffCostFunction<ReprojectionCost<5>, 2, kPoseSize, 3, kCameraSize>(new ReprojectionCost<5>(observed, pp));
    default: THROW_ERROR("bundle adjustment: unsupported parameter count " << num_params);
  }
}

// Ceres copies of the model's variables.
using PoseBlock = std::array<double, kPoseSize>;      // angle-axis, translation
using CameraBlock = std::array<double, kCameraSize>;  // model parameters, zero padded

PoseBlock ToPoseBlock(const Rigid3d& cam_from_world) {
  const Eigen::Quaterniond& q = cam_from_world.rotation;
  const double qv[4] = {q.w(), q.x(), q.y(), q.z()};
  PoseBlock pose;
  ceres::QuaternionToAngleAxis(qv, pose.data());
  for (int k = 0; k < 3; ++k) pose[3 + k] = cam_from_world.translation(k);
  return pose;
}

CameraBlock ToCameraBlock(const Camera& camera) {
  CameraBlock block{};
  std::copy(camera.params.begin(), camera.params.end(), block.begin());
  return block;
}

struct Problem {
  std::map<camera_t, CameraBlock> cameras;
  std::map<image_t, PoseBlock> poses;
  std::vector<point3D_t> point_ids;
  std::vector<Eigen::Vector3d> points;
  std::vector<char> in_solve;
};

Problem CopyVariables(const Reconstruction& model) {
  Problem x;
  for (const auto& [id, camera] : model.Cameras()) x.cameras[id] = ToCameraBlock(camera);
  for (const auto& [id, image] : model.Images()) x.poses[id] = ToPoseBlock(image.cam_from_world);
  for (const point3D_t id : model.Point3DIds()) {
    x.point_ids.push_back(id);
    x.points.push_back(model.GetPoint3D(id).xyz);
  }
  return x;
}

void WriteBack(const Problem& x, Reconstruction* model) {
  for (const auto& [id, block] : x.cameras) {
    std::vector<double>& params = model->GetCamera(id).params;
    std::copy(block.begin(), block.begin() + params.size(), params.begin());
  }
  for (const auto& [id, pose] : x.poses) {
    Image& image = model->GetImage(id);
    double q[4];
    ceres::AngleAxisToQuaternion(pose.data(), q);
    image.cam_from_world.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
    image.cam_from_world.translation = Eigen::Vector3d(pose[3], pose[4], pose[5]);
  }
  for (size_t k = 0; k < x.point_ids.size(); ++k) model->GetPoint3D(x.point_ids[k]).xyz = x.points[k];
}

// Points of the joint solve: all, or a stride over the points that reaches
// max_num_observations (deterministic, spread over the whole scene).
std::vector<char> SelectSolvePoints(const Reconstruction& model, const Problem& x, size_t max_num_observations) {
  const size_t total = model.ComputeNumObservations();
  std::vector<char> in_solve(x.point_ids.size(), 1);
  if (total <= max_num_observations) return in_solve;
  const double stride = static_cast<double>(total) / static_cast<double>(max_num_observations);
  double next = 0;
  for (size_t k = 0; k < x.point_ids.size(); ++k) {
    in_solve[k] = static_cast<double>(k) >= next ? 1 : 0;
    if (in_solve[k]) next += stride;
  }
  return in_solve;
}

std::unique_ptr<ceres::LossFunction> MakeLoss(const BundleAdjustmentOptions& options) {
  if (options.loss == "cauchy") return std::make_unique<ceres::CauchyLoss>(options.loss_scale);
  if (options.loss == "huber") return std::make_unique<ceres::HuberLoss>(options.loss_scale);
  return nullptr;
}

// The joint Levenberg-Marquardt solve over the points flagged in_solve.
ceres::Solver::Summary SolveJoint(const BundleAdjustmentOptions& options, const Reconstruction& model,
                                  bool refine_principal_point, Problem* x) {
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options);
  auto* ordering = new ceres::ParameterBlockOrdering;
  std::map<image_t, size_t> num_image_obs;
  for (size_t k = 0; k < x->point_ids.size(); ++k) {
    if (!x->in_solve[k]) continue;
    const Point3D& point = model.GetPoint3D(x->point_ids[k]);
    for (const TrackElement& el : point.track) {
      const Image& image = model.GetImage(el.image_id);
      CameraBlock& camera = x->cameras.at(image.camera_id);
      PoseBlock& pose = x->poses.at(el.image_id);
      const Camera& cam = model.GetCamera(image.camera_id);
      problem.AddResidualBlock(CreateCost(static_cast<int>(cam.params.size()), image.points2D[el.point2D_idx].xy,
                                          refine_principal_point ? nullptr : &cam.params[1]),
                               loss.get(), pose.data(), x->points[k].data(), camera.data());
      ++num_image_obs[el.image_id];
    }
    ordering->AddElementToGroup(x->points[k].data(), 0);
  }
  for (auto& [id, pose] : x->poses) {
    if (problem.HasParameterBlock(pose.data())) ordering->AddElementToGroup(pose.data(), 1);
  }
  // Gauge: the image with most observations keeps its pose (6 dof); the
  // scale is left to the LM damping (a SubsetManifold on a second pose would
  // break the static block structure, and the start fixes the scale well).
  image_t anchor = 0;
  size_t anchor_count = 0;
  for (const auto& [id, count] : num_image_obs) {
    if (count > anchor_count) {
      anchor = id;
      anchor_count = count;
    }
  }
  if (anchor_count > 0) problem.SetParameterBlockConstant(x->poses[anchor].data());
  for (auto& [id, params] : x->cameras) {
    if (!problem.HasParameterBlock(params.data())) continue;
    ordering->AddElementToGroup(params.data(), 1);
    const Camera& camera = model.GetCamera(id);
    const bool refine_focal =
        options.refine_focal_length && (!camera.has_prior_focal_length || options.refine_prior_focal_length);
    // A fixed principal point lives in the residuals (its columns are zero).
    std::vector<int> constant;
    if (!refine_focal) constant.push_back(0);
    const int num_params = static_cast<int>(camera.params.size());
    if (!options.refine_extra_params) {
      for (int k = 3; k < num_params; ++k) constant.push_back(k);
    }
    const int num_free = num_params - static_cast<int>(constant.size()) - (refine_principal_point ? 0 : 2);
    if (num_free == 0) {
      problem.SetParameterBlockConstant(params.data());
    } else if (!constant.empty()) {
      // Rare (fixed focal or distortion): a dynamic block structure.
      for (int k = num_params; k < kCameraSize; ++k) constant.push_back(k);
      if (!refine_principal_point) {
        constant.push_back(1);
        constant.push_back(2);
      }
      problem.SetManifold(params.data(), new ceres::SubsetManifold(kCameraSize, constant));
    }
  }
  ceres::Solver::Options solver_options;
  const bool direct = static_cast<int>(x->poses.size()) <= options.max_num_images_direct_solver;
  // The shared intrinsics couple every camera: the reduced system is dense.
  solver_options.linear_solver_type = direct ? ceres::DENSE_SCHUR : ceres::ITERATIVE_SCHUR;
  solver_options.preconditioner_type = ceres::SCHUR_JACOBI;
  solver_options.linear_solver_ordering.reset(ordering);
  solver_options.max_num_iterations = options.max_num_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.num_threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
  solver_options.logging_type = ceres::SILENT;
  std::string error;
  THROW_CHECK_MSG(solver_options.IsValid(&error), "bundle adjustment: " << error);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  
  return summary;
}

// Gauss-Newton on one point with its cameras fixed (the points left out of the
// joint solve), robustly weighted as the joint solve.
void RefinePoint(const BundleAdjustmentOptions& options, const Reconstruction& model, const Problem& x,
                 const Point3D& point, Eigen::Vector3d* xyz) {
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<const double*> poses, cameras;
  for (const TrackElement& el : point.track) {
    const Image& image = model.GetImage(el.image_id);
    costs.emplace_back(CreateCost(static_cast<int>(model.GetCamera(image.camera_id).params.size()),
                                  image.points2D[el.point2D_idx].xy));
    poses.push_back(x.poses.at(el.image_id).data());
    cameras.push_back(x.cameras.at(image.camera_id).data());
  }
  const std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options);
  for (int it = 0; it < 3; ++it) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (size_t o = 0; o < costs.size(); ++o) {
      const double* params[3] = {poses[o], xyz->data(), cameras[o]};
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, 3, Eigen::RowMajor> J;
      double* jacobians[3] = {nullptr, J.data(), nullptr};
      if (!costs[o]->Evaluate(params, r.data(), jacobians)) return;
      double rho[3] = {r.squaredNorm(), 1, 0};
      if (loss) loss->Evaluate(r.squaredNorm(), rho);
      H += rho[1] * J.transpose() * J;
      g += rho[1] * J.transpose() * r;
    }
    const Eigen::Vector3d step = (H + 1e-9 * Eigen::Matrix3d::Identity()).ldlt().solve(-g);
    if (!step.allFinite()) return;
    *xyz += step;
    if (step.norm() < 1e-10 * (1 + xyz->norm())) return;
  }
}

// Removes observations with an error above the threshold (or behind the
// camera) and points left with fewer than two; returns the removed observations.
size_t FilterObservations(double max_error, Reconstruction* model, size_t* num_deleted_points) {
  size_t removed = 0;
  std::vector<point3D_t> to_delete;
  for (const point3D_t id : model->Point3DIds()) {
    Point3D& point = model->GetPoint3D(id);
    std::vector<TrackElement> kept;
    for (const TrackElement& el : point.track) {
      Image& image = model->GetImage(el.image_id);
      const auto proj = model->GetCamera(image.camera_id).ProjectPoint(image.cam_from_world * point.xyz);
      if (proj && (*proj - image.points2D[el.point2D_idx].xy).norm() <= max_error) {
        kept.push_back(el);
      } else {
        image.points2D[el.point2D_idx].point3D_id = kInvalidPoint3DId;
        ++removed;
      }
    }
    point.track = std::move(kept);
    if (point.track.size() < 2) to_delete.push_back(id);
  }
  for (const point3D_t id : to_delete) model->DeletePoint3D(id);
  *num_deleted_points += to_delete.size();
  return removed;
}

void UpdatePointErrors(Reconstruction* model) {
  for (const point3D_t id : model->Point3DIds()) {
    Point3D& point = model->GetPoint3D(id);
    double sum = 0;
    for (const TrackElement& el : point.track) {
      const Image& image = model->GetImage(el.image_id);
      const auto proj = model->GetCamera(image.camera_id).ProjectPoint(image.cam_from_world * point.xyz);
      sum += proj ? (*proj - image.points2D[el.point2D_idx].xy).norm() : 0.0;
    }
    point.error = point.track.empty() ? -1.0 : sum / point.track.size();
  }
}

}  // namespace

bool BundleAdjustmentResidual(const Camera& camera, const Rigid3d& cam_from_world, const Eigen::Vector3d& xyz,
                              const Eigen::Vector2d& observed, Eigen::Vector2d* residual) {
  const int num_params = NumModelParams(camera.model_id);
  if (num_params == 0 || static_cast<int>(camera.params.size()) != num_params) return false;
  const std::unique_ptr<ceres::CostFunction> cost(CreateCost(num_params, observed));
  const PoseBlock pose = ToPoseBlock(cam_from_world);
  const CameraBlock block = ToCameraBlock(camera);
  const double* params[3] = {pose.data(), xyz.data(), block.data()};
  return cost->Evaluate(params, residual->data(), nullptr);
}

void RunBundleAdjustment(const BundleAdjustmentOptions& options, Reconstruction* reconstruction,
                         BundleAdjustmentSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper bundle adjustment options");
  BundleAdjustmentSummary local;
  BundleAdjustmentSummary& s = summary ? *summary : local;
  s = BundleAdjustmentSummary();
  Timer timer;
  for (const auto& [id, camera] : reconstruction->Cameras()) {
    THROW_CHECK_MSG(NumModelParams(camera.model_id) == static_cast<int>(camera.params.size()),
                    "bundle adjustment: camera " << id << " has the unsupported model " << camera.ModelName()
                                                 << " (SIMPLE_PINHOLE, SIMPLE_RADIAL or RADIAL)");
  }
  s.initial_mean_error = reconstruction->ComputeMeanReprojectionError();
  // One solve of the whole model (points outside the joint solve are refined
  // afterwards with the cameras fixed); returns Ceres' summary.
  auto solve = [&](bool refine_principal_point, size_t max_num_observations) {
    Problem x = CopyVariables(*reconstruction);
    x.in_solve = SelectSolvePoints(*reconstruction, x, max_num_observations);
    const ceres::Solver::Summary solver_summary = SolveJoint(options, *reconstruction, refine_principal_point, &x);
    ++s.num_solves;
    s.num_iterations += static_cast<int>(solver_summary.iterations.size());
    LOG(INFO) << "Bundle adjustment solve " << s.num_solves << (refine_principal_point ? " (principal point free)" : "")
              << ": " << solver_summary.num_residual_blocks << " observations, cost " << solver_summary.initial_cost
              << " -> " << solver_summary.final_cost << " in " << solver_summary.iterations.size() << " iterations ("
              << solver_summary.total_time_in_seconds << " s, " << solver_summary.message << ")";
    const size_t num_in_solve = static_cast<size_t>(std::count(x.in_solve.begin(), x.in_solve.end(), 1));
    if (max_num_observations == options.max_num_observations) s.num_points_in_solve = num_in_solve;
    if (num_in_solve < x.point_ids.size()) {
#pragma omp parallel for schedule(dynamic, 64)
      for (int k = 0; k < static_cast<int>(x.point_ids.size()); ++k) {
        if (!x.in_solve[k]) {
          RefinePoint(options, *reconstruction, x, reconstruction->GetPoint3D(x.point_ids[k]), &x.points[k]);
        }
      }
    }
    WriteBack(x, reconstruction);
    return solver_summary;
  };
  if (reconstruction->NumPoints3D() == 0) return;
  const bool free_pp = options.principal_point == "refine";
  solve(free_pp, options.max_num_observations);
  if (options.max_reprojection_error > 0) {
    const size_t removed = FilterObservations(options.max_reprojection_error, reconstruction, &s.num_deleted_points);
    s.num_filtered_observations += removed;
    // Without removals a second solve would start where the first ended.
    if (removed > 0 && reconstruction->NumPoints3D() > 0) solve(free_pp, options.max_num_observations);
  }
  if (options.principal_point == "auto" && reconstruction->NumPoints3D() > 0) {
    // Likelihood-ratio test from the converged fixed-centre solution: the
    // principal point stays free only when freeing it lowers the cost far
    // beyond what 2 extra parameters per camera fit out of pure noise (the
    // noise variance is estimated from the residuals themselves).
    // On large scenes the test runs on a point subset, first re-converged with
    // the centre fixed (a subset alone fits the poses a little better than the
    // whole, which must not count for the principal point); the full solve
    // with the principal point free follows only when it is kept.
    const Reconstruction fixed = *reconstruction;
    const size_t test_observations = std::min(options.max_num_observations, options.principal_point_test_observations);
    const bool subset = reconstruction->ComputeNumObservations() > test_observations;
    if (subset) solve(false, test_observations);
    const ceres::Solver::Summary free = solve(true, test_observations);
    const double sigma2 = 2.0 * free.final_cost / std::max(1, free.num_residuals);
    const double statistic = sigma2 > 0 ? 2.0 * (free.initial_cost - free.final_cost) / sigma2 : 0.0;
    s.principal_point_statistic = statistic;
    s.principal_point_refined = statistic > options.principal_point_min_statistic * reconstruction->NumCameras();
    LOG(INFO) << "Bundle adjustment: freeing the principal point lowers the cost by " << statistic
              << " noise variances (needed: " << options.principal_point_min_statistic * reconstruction->NumCameras()
              << "): " << (s.principal_point_refined ? "kept" : "reverted to the fixed centre");
    if (!s.principal_point_refined) {
      *reconstruction = fixed;
    } else if (subset) {
      solve(true, options.max_num_observations);
    }
  } else {
    s.principal_point_refined = free_pp;
  }
  UpdatePointErrors(reconstruction);
  s.num_points = reconstruction->NumPoints3D();
  s.num_observations = reconstruction->ComputeNumObservations();
  s.final_mean_error = reconstruction->ComputeMeanReprojectionError();
  s.seconds = timer.ElapsedSeconds();
}

}  // namespace salientgs
