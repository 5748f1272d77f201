#include "colmap_ext/global_sfm/bundle_adjustment.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <unordered_map>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <omp.h>

#include <Eigen/Dense>

#include "colmap_ext/global_sfm/reprojection_cost.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {

bool BundleAdjustmentOptions::Check() const {
  CHECK_OPTION_GE(max_num_iterations, 1);
  CHECK_OPTION_ENUM(loss);
  CHECK_OPTION_GT(loss_scale, 0.0);
  CHECK_OPTION_ENUM(principal_point);
  CHECK_OPTION_GE(principal_point_min_statistic, 0.0);
  CHECK_OPTION_GE(principal_point_test_observations, size_t(100));
  CHECK_OPTION_GE(max_reprojection_error, 0.0);
  CHECK_OPTION_GE(max_num_observations, size_t(100));
  CHECK_OPTION_GE(num_refinement_rounds, 0);
  CHECK_OPTION_ENUM(linear_solver);
  CHECK_OPTION_GE(max_num_images_direct_solver, 2);
  CHECK_OPTION_ENUM(preconditioner);
  CHECK_OPTION_GT(function_tolerance, 0.0);
  CHECK_OPTION_IMPL(num_threads == -1 || num_threads >= 1, "num_threads", num_threads << " must be -1 or >= 1");
  return true;
}

namespace {

int NumModelParams(CameraModelId model) {
  switch (model) {
    case CameraModelId::kSimplePinhole: return 3;
    case CameraModelId::kSimpleRadial: return 4;
    case CameraModelId::kRadial: return 5;
    default: return 0;
  }
}

// principal_point_fixed: read at each evaluation; null = free.
ceres::CostFunction* CreateCost(int num_params, const Eigen::Vector2d& observed,
                                const bool* principal_point_fixed = nullptr) {
  switch (num_params) {
    case 3: return new AnalyticReprojectionCost<3>(observed, principal_point_fixed);
    case 4: return new AnalyticReprojectionCost<4>(observed, principal_point_fixed);
    case 5: return new AnalyticReprojectionCost<5>(observed, principal_point_fixed);
    default: THROW_ERROR("bundle adjustment: unsupported parameter count " << num_params);
  }
}

// Ceres copies of the model's variables.
using PoseBlock = std::array<double, kPoseBlockSize>;      // angle-axis, translation
using CameraBlock = std::array<double, kCameraBlockSize>;  // model parameters, zero padded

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

struct Variables {
  std::map<camera_t, CameraBlock> cameras;
  std::map<image_t, PoseBlock> poses;
  std::vector<point3D_t> point_ids;
  std::vector<Eigen::Vector3d> points;
};

Variables CopyVariables(const Reconstruction& model) {
  Variables x;
  for (const auto& [id, camera] : model.Cameras()) x.cameras[id] = ToCameraBlock(camera);
  for (const auto& [id, image] : model.Images()) x.poses[id] = ToPoseBlock(image.cam_from_world);
  x.point_ids.reserve(model.NumPoints3D());
  x.points.reserve(model.NumPoints3D());
  for (const auto& [id, point] : model.Points3D()) {
    x.point_ids.push_back(id);
    x.points.push_back(point.xyz);
  }
  return x;
}

void WriteBack(const Variables& x, Reconstruction* model) {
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
std::vector<char> SelectSolvePoints(const Reconstruction& model, const Variables& x, size_t max_num_observations) {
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
  switch (options.loss) {
    case BundleAdjustmentLoss::kCauchy: return std::make_unique<ceres::CauchyLoss>(options.loss_scale);
    case BundleAdjustmentLoss::kHuber: return std::make_unique<ceres::HuberLoss>(options.loss_scale);
    case BundleAdjustmentLoss::kTrivial: break;
  }
  return nullptr;
}

ceres::LinearSolverType ChooseLinearSolver(const BundleAdjustmentOptions& options, int num_images) {
  using Solver = BundleAdjustmentLinearSolver;
  Solver solver = options.linear_solver;
  if (solver == Solver::kAuto) {
    solver = num_images <= options.max_num_images_direct_solver ? Solver::kDenseSchur : Solver::kIterativeSchur;
  }
  if (solver == Solver::kSparseSchur && !ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
    solver = Solver::kIterativeSchur;
  }
  switch (solver) {
    case Solver::kDenseSchur: return ceres::DENSE_SCHUR;
    case Solver::kSparseSchur: return ceres::SPARSE_SCHUR;
    case Solver::kAuto:
    case Solver::kIterativeSchur: break;
  }
  return ceres::ITERATIVE_SCHUR;
}

// The joint problem over the points flagged in_solve, built once and solved
// with the principal point fixed or free (a flag its residuals read).
class JointProblem {
 public:
  JointProblem(const BundleAdjustmentOptions& options, const Reconstruction& model, const std::vector<char>& in_solve,
               Variables* x)
      : options_(options), model_(model), x_(x), loss_(MakeLoss(options)), problem_(ProblemOptions()) {
    // Per image, what its residuals need (one lookup per image, not per observation).
    struct ImageRef {
      double* pose;
      double* camera;
      int num_params;
      const std::vector<Point2D>* points2D;
      size_t num_obs = 0;
    };
    std::unordered_map<image_t, ImageRef> images;
    images.reserve(model.NumImages());
    for (const auto& [id, image] : model.Images()) {
      images[id] = ImageRef{x->poses.at(id).data(), x->cameras.at(image.camera_id).data(), camera_size(image.camera_id),
                            &image.points2D};
    }
    costs_.reserve(model.ComputeNumObservations());
    for (size_t k = 0; k < x->point_ids.size(); ++k) {
      if (!in_solve[k]) continue;
      for (const TrackElement& el : model.GetPoint3D(x->point_ids[k]).track) {
        ImageRef& image = images.at(el.image_id);
        costs_.emplace_back(CreateCost(image.num_params, (*image.points2D)[el.point2D_idx].xy, &principal_point_fixed_));
        problem_.AddResidualBlock(costs_.back().get(), loss_.get(), image.pose, x->points[k].data(), image.camera);
        ++image.num_obs;
      }
      point_blocks_.push_back(x->points[k].data());
    }
    std::map<image_t, size_t> num_image_obs;  // ordered: a deterministic anchor
    for (const auto& [id, image] : images) {
      if (image.num_obs > 0) num_image_obs[id] = image.num_obs;
    }
    num_images_ = static_cast<int>(num_image_obs.size());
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
    if (anchor_count > 0) problem_.SetParameterBlockConstant(x->poses.at(anchor).data());
    for (auto& [id, params] : x->cameras) {
      if (!problem_.HasParameterBlock(params.data())) continue;
      const std::vector<int> constant = ConstantCameraParams(id);
      if (!constant.empty() && static_cast<int>(constant.size()) < camera_size(id)) {
        // Rare (fixed focal or distortion): a dynamic block structure.
        std::vector<int> padded = constant;
        for (int k = camera_size(id); k < kCameraBlockSize; ++k) padded.push_back(k);
        problem_.SetManifold(params.data(), new ceres::SubsetManifold(kCameraBlockSize, padded));
      }
    }
  }

  int num_residuals() const { return problem_.NumResiduals(); }

  ceres::Solver::Summary Solve(bool refine_principal_point, int max_num_iterations,
                               ceres::IterationCallback* callback = nullptr) {
    principal_point_fixed_ = !refine_principal_point;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (double* point : point_blocks_) ordering->AddElementToGroup(point, 0);
    for (auto& [id, pose] : x_->poses) {
      if (problem_.HasParameterBlock(pose.data())) ordering->AddElementToGroup(pose.data(), 1);
    }
    for (auto& [id, params] : x_->cameras) {
      if (!problem_.HasParameterBlock(params.data())) continue;
      ordering->AddElementToGroup(params.data(), 1);
      // A fixed principal point has zero columns; without other free
      // parameters the block is constant.
      const int num_free = camera_size(id) - static_cast<int>(ConstantCameraParams(id).size()) -
                           (refine_principal_point ? 0 : 2);
      if (num_free == 0) {
        problem_.SetParameterBlockConstant(params.data());
      } else {
        problem_.SetParameterBlockVariable(params.data());
      }
    }
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = ChooseLinearSolver(options_, num_images_);
    solver_options.preconditioner_type = options_.preconditioner == BundleAdjustmentPreconditioner::kJacobi ? ceres::JACOBI : ceres::SCHUR_JACOBI;
    solver_options.linear_solver_ordering = ordering;
    solver_options.max_num_iterations = max_num_iterations;
    solver_options.function_tolerance = options_.function_tolerance;
    solver_options.num_threads = options_.num_threads > 0 ? options_.num_threads : omp_get_max_threads();
    solver_options.logging_type = ceres::SILENT;
    if (callback != nullptr) solver_options.callbacks.push_back(callback);
    std::string error;
    THROW_CHECK_MSG(solver_options.IsValid(&error), "bundle adjustment: " << error);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem_, &summary);
    return summary;
  }

 private:
  static ceres::Problem::Options ProblemOptions() {
    ceres::Problem::Options options;
    // Costs and loss are owned here (Ceres would count references per cost).
    options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    options.manifold_ownership = ceres::TAKE_OWNERSHIP;
    // The blocks are distinct arrays of the sizes declared by the costs.
    options.disable_all_safety_checks = true;
    return options;
  }

  int camera_size(camera_t id) const { return static_cast<int>(model_.GetCamera(id).params.size()); }

  // Focal and distortion slots held constant by the options.
  std::vector<int> ConstantCameraParams(camera_t id) const {
    const Camera& camera = model_.GetCamera(id);
    std::vector<int> constant;
    if (!options_.refine_focal_length || (camera.has_prior_focal_length && !options_.refine_prior_focal_length)) {
      constant.push_back(0);
    }
    if (!options_.refine_extra_params) {
      for (int k = 3; k < camera_size(id); ++k) constant.push_back(k);
    }
    return constant;
  }

  const BundleAdjustmentOptions& options_;
  const Reconstruction& model_;
  Variables* x_;
  bool principal_point_fixed_ = true;
  const std::unique_ptr<ceres::LossFunction> loss_;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs_;  // outlive problem_
  ceres::Problem problem_;
  std::vector<double*> point_blocks_;
  int num_images_ = 0;
};

// Stops the principal-point-free test solve once its decision is clear: the
// likelihood-ratio statistic already beyond the threshold (keep), or, after
// two steps, so far below it that ten more steps like the last could not
// reach it (revert; the drop shrinks geometrically near the optimum).
class PrincipalPointTestCallback : public ceres::IterationCallback {
 public:
  PrincipalPointTestCallback(double threshold, int num_residuals)
      : threshold_(threshold), num_residuals_(std::max(1, num_residuals)) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    if (it.iteration == 0) {
      initial_cost_ = it.cost;
      return ceres::SOLVER_CONTINUE;
    }
    const double sigma2 = 2.0 * it.cost / num_residuals_;
    if (sigma2 <= 0) return ceres::SOLVER_CONTINUE;
    const double statistic = 2.0 * (initial_cost_ - it.cost) / sigma2;
    const double last = it.step_is_successful ? 2.0 * it.cost_change / sigma2 : 0.0;
    if (statistic > threshold_ || (it.iteration >= 2 && statistic + 10 * last < threshold_)) {
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const double threshold_;
  const int num_residuals_;
  double initial_cost_ = 0;
};

// A few robustly weighted Gauss-Newton steps on one parameter block of size N
// from its n residuals, linearize(i, &r, &J) evaluating residual i and its
// Jacobian at the current values (the other blocks held fixed).
template <int N, typename Linearize>
void RefineBlock(const ceres::LossFunction* loss, size_t n, const Linearize& linearize, double* values,
                 int num_steps) {
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  Eigen::Map<Vector> x(values);
  for (int step_index = 0; step_index < num_steps; ++step_index) {
    Matrix H = Matrix::Zero();
    Vector g = Vector::Zero();
    for (size_t i = 0; i < n; ++i) {
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, N> J;
      linearize(i, &r, &J);
      double rho[3] = {r.squaredNorm(), 1, 0};
      if (loss) loss->Evaluate(r.squaredNorm(), rho);
      H.noalias() += rho[1] * J.transpose() * J;
      g.noalias() += rho[1] * J.transpose() * r;
    }
    const Vector step = (H + 1e-9 * (1 + H.diagonal().maxCoeff()) * Matrix::Identity()).ldlt().solve(-g);
    if (!step.allFinite()) return;
    x += step;
    if (step.norm() < 1e-10 * (1 + x.norm())) return;
  }
}

// The pixel residual of an observation of the camera-frame point p and its
// derivative by p, for the camera's parameter count.
void ProjectObservation(int num_params, const double* camera, const Eigen::Vector3d& p, const Eigen::Vector2d& observed,
                        Eigen::Vector2d* residual, Eigen::Matrix<double, 2, 3>* J_p) {
  const auto project = [&](const auto& projection) {
    *residual = projection.residual;
    *J_p = projection.PointJacobian();
  };
  switch (num_params) {
    case 3: return project(CameraProjection<3>(camera, p, observed));
    case 4: return project(CameraProjection<4>(camera, p, observed));
    default: return project(CameraProjection<5>(camera, p, observed));
  }
}

// Brings the points left out of the joint solve (and the poses, from all
// observations) to the joint solution: the subset fits the cameras with
// fewer observations than the model holds, so its poses are refined in turn
// with the points fixed (independent 6-parameter problems, the intrinsics
// kept) and the points with the poses fixed (3-parameter problems). Each
// pose's rotation is computed once per step, not once per observation
// (a sizeable share of the rounds' time otherwise).
void RefineOutsideSolve(const BundleAdjustmentOptions& options, const Reconstruction& model,
                        const std::vector<char>& in_solve, Variables* x) {
  const std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options);
  struct ImageRef {
    double* pose;
    const double* camera;
    int num_params;
    const std::vector<Point2D>* points2D;
  };
  std::vector<ImageRef> images;
  std::unordered_map<image_t, int> index_of_image;
  index_of_image.reserve(model.NumImages());
  for (const auto& [id, image] : model.Images()) {
    index_of_image[id] = static_cast<int>(images.size());
    images.push_back(ImageRef{x->poses.at(id).data(), x->cameras.at(image.camera_id).data(),
                              static_cast<int>(model.GetCamera(image.camera_id).params.size()), &image.points2D});
  }
  // Observations ordered by point (point k owns [point_begin[k], point_begin[k + 1])),
  // and per image the indices of its observations.
  struct Observation {
    Eigen::Vector2d xy;
    int image;
    int point;
  };
  std::vector<Observation> observations;
  observations.reserve(model.ComputeNumObservations());
  std::vector<size_t> point_begin(x->point_ids.size() + 1, 0);
  std::vector<std::vector<size_t>> image_observations(images.size());
  for (size_t k = 0; k < x->point_ids.size(); ++k) {
    point_begin[k] = observations.size();
    for (const TrackElement& el : model.GetPoint3D(x->point_ids[k]).track) {
      const int i = index_of_image.at(el.image_id);
      image_observations[i].push_back(observations.size());
      observations.push_back(Observation{(*images[i].points2D)[el.point2D_idx].xy, i, static_cast<int>(k)});
    }
  }
  point_begin.back() = observations.size();
  const int num_points = static_cast<int>(x->point_ids.size());
  const int num_images = static_cast<int>(images.size());
  std::vector<Eigen::Matrix3d> rotations(num_images);
  // Gauss-Newton steps: from the cameras of the solve, each point starts off
  // by a (small) triangulation update; later updates are tiny and one step
  // each suffices (more steps per round do not improve the result).
  auto refine_points = [&](bool all) {
#pragma omp parallel for schedule(static)
    for (int i = 0; i < num_images; ++i) rotations[i] = AngleAxisRotation(images[i].pose).R;
#pragma omp parallel for schedule(dynamic, 256)
    for (int k = 0; k < num_points; ++k) {
      if (!all && in_solve[k]) continue;
      const Observation* first = observations.data() + point_begin[k];
      const Eigen::Map<const Eigen::Vector3d> X(x->points[k].data());
      RefineBlock<3>(
          loss.get(), point_begin[k + 1] - point_begin[k],
          [&](size_t j, Eigen::Vector2d* r, Eigen::Matrix<double, 2, 3>* J) {
            const ImageRef& image = images[first[j].image];
            const Eigen::Matrix3d& R = rotations[first[j].image];
            Eigen::Matrix<double, 2, 3> J_p;
            ProjectObservation(image.num_params, image.camera, R * X + Eigen::Map<const Eigen::Vector3d>(image.pose + 3),
                               first[j].xy, r, &J_p);
            *J = J_p * R;
          },
          x->points[k].data(), all ? 1 : 2);
    }
  };
  refine_points(false);
  for (int round = 0; round < options.num_refinement_rounds; ++round) {
#pragma omp parallel for schedule(dynamic, 4)
    for (int i = 0; i < num_images; ++i) {
      const ImageRef& image = images[i];
      const std::vector<size_t>& indices = image_observations[i];
      const AngleAxisRotation rotation(image.pose);
      const Eigen::Map<const Eigen::Vector3d> t(image.pose + 3);
      RefineBlock<6>(
          loss.get(), indices.size(),
          [&](size_t j, Eigen::Vector2d* r, Eigen::Matrix<double, 2, 6>* J) {
            const Observation& obs = observations[indices[j]];
            const Eigen::Map<const Eigen::Vector3d> X(x->points[obs.point].data());
            const Eigen::Vector3d RX = rotation.R * X;
            Eigen::Matrix<double, 2, 3> J_p;
            ProjectObservation(image.num_params, image.camera, RX + t, obs.xy, r, &J_p);
            J->leftCols<3>() = J_p * rotation.RotatedPointJacobian(X, RX);
            J->rightCols<3>() = J_p;
          },
          image.pose, 1);
    }
    refine_points(true);
  }
}

// The reprojection error (pixels) of every observation, point by point in
// Point3DIds() order (point k's in [begin[k], begin[k + 1])); -1 behind the
// camera. In parallel: a pass over every observation is not negligible on
// large scenes, and it runs several times per adjustment.
struct ObservationErrors {
  std::vector<point3D_t> point_ids;
  std::vector<size_t> begin;
  std::vector<double> errors;
};

ObservationErrors ComputeObservationErrors(const Reconstruction& model) {
  ObservationErrors e;
  e.point_ids = model.Point3DIds();
  const int num_points = static_cast<int>(e.point_ids.size());
  e.begin.assign(num_points + 1, 0);
  for (int k = 0; k < num_points; ++k) e.begin[k + 1] = e.begin[k] + model.GetPoint3D(e.point_ids[k]).track.size();
  e.errors.resize(e.begin.back());
#pragma omp parallel for schedule(dynamic, 256)
  for (int k = 0; k < num_points; ++k) {
    const Point3D& point = model.GetPoint3D(e.point_ids[k]);
    for (size_t j = 0; j < point.track.size(); ++j) {
      const TrackElement& el = point.track[j];
      const Image& image = model.GetImage(el.image_id);
      const auto proj = model.GetCamera(image.camera_id).ProjectPoint(image.cam_from_world * point.xyz);
      e.errors[e.begin[k] + j] = proj ? (*proj - image.points2D[el.point2D_idx].xy).norm() : -1.0;
    }
  }
  return e;
}

// Mean of the finite errors (as Reconstruction::ComputeMeanReprojectionError).
double MeanError(const ObservationErrors& e) {
  double total = 0;
  size_t count = 0;
  for (const double error : e.errors) {
    if (error < 0) continue;
    total += error;
    ++count;
  }
  return count == 0 ? 0.0 : total / count;
}

// Removes observations with an error above the threshold (or behind the
// camera) and points left with fewer than two; returns the removed observations.
size_t FilterObservations(double max_error, Reconstruction* model, size_t* num_deleted_points) {
  const ObservationErrors e = ComputeObservationErrors(*model);
  size_t removed = 0;
  std::vector<point3D_t> to_delete;
  for (size_t k = 0; k < e.point_ids.size(); ++k) {
    Point3D& point = model->GetPoint3D(e.point_ids[k]);
    std::vector<TrackElement> kept;
    for (size_t j = 0; j < point.track.size(); ++j) {
      const TrackElement& el = point.track[j];
      const double error = e.errors[e.begin[k] + j];
      if (error >= 0 && error <= max_error) {
        kept.push_back(el);
      } else {
        model->GetImage(el.image_id).points2D[el.point2D_idx].point3D_id = kInvalidPoint3DId;
        ++removed;
      }
    }
    if (kept.size() < point.track.size()) point.track = std::move(kept);
    if (point.track.size() < 2) to_delete.push_back(e.point_ids[k]);
  }
  for (const point3D_t id : to_delete) model->DeletePoint3D(id);
  *num_deleted_points += to_delete.size();
  return removed;
}

// Sets each point's mean error and returns the mean over all observations.
double UpdatePointErrors(Reconstruction* model) {
  const ObservationErrors e = ComputeObservationErrors(*model);
  for (size_t k = 0; k < e.point_ids.size(); ++k) {
    Point3D& point = model->GetPoint3D(e.point_ids[k]);
    double sum = 0;
    for (size_t j = e.begin[k]; j < e.begin[k + 1]; ++j) sum += std::max(0.0, e.errors[j]);
    point.error = point.track.empty() ? -1.0 : sum / point.track.size();
  }
  return MeanError(e);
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
  s.initial_mean_error = MeanError(ComputeObservationErrors(*reconstruction));
  if (reconstruction->NumPoints3D() == 0) return;
  bool last_solve_converged = true;
  auto log_solve = [&](const ceres::Solver::Summary& solver_summary, bool refine_principal_point, const char* what) {
    last_solve_converged = solver_summary.termination_type == ceres::CONVERGENCE;
    ++s.num_solves;
    s.num_iterations += static_cast<int>(solver_summary.iterations.size());
    LOG(INFO) << "Bundle adjustment solve " << s.num_solves << what
              << (refine_principal_point ? " (principal point free)" : "") << ": " << solver_summary.num_residual_blocks
              << " observations, " << ceres::LinearSolverTypeToString(solver_summary.linear_solver_type_used)
              << ", cost " << solver_summary.initial_cost << " -> " << solver_summary.final_cost << " in "
              << solver_summary.iterations.size() << " iterations (" << solver_summary.total_time_in_seconds
              << " s, of which linear solver " << solver_summary.linear_solver_time_in_seconds << " s; "
              << solver_summary.message << ")";
  };
  // A joint problem over the model's variables (or a point subset of them).
  struct Joint {
    Variables x;
    std::vector<char> in_solve;
    std::unique_ptr<JointProblem> problem;
  };
  auto build = [&](size_t max_num_observations) {
    auto joint = std::make_unique<Joint>();
    joint->x = CopyVariables(*reconstruction);
    joint->in_solve = SelectSolvePoints(*reconstruction, joint->x, max_num_observations);
    joint->problem = std::make_unique<JointProblem>(options, *reconstruction, joint->in_solve, &joint->x);
    return joint;
  };
  // Writes a solution back; after a subset solve the other points and all
  // poses are first refined (on a copy: the joint problem stays at its own
  // optimum, from which the principal-point test may continue it).
  auto write_back = [&](Joint* joint) {
    s.num_points_in_solve = static_cast<size_t>(std::count(joint->in_solve.begin(), joint->in_solve.end(), 1));
    if (s.num_points_in_solve < joint->x.point_ids.size()) {
      Variables refined = joint->x;
      RefineOutsideSolve(options, *reconstruction, joint->in_solve, &refined);
      WriteBack(refined, reconstruction);
    } else {
      WriteBack(joint->x, reconstruction);
    }
  };
  const bool free_pp = options.principal_point == PrincipalPointMode::kRefine;
  const size_t max_solve_observations =
      std::max(options.max_num_observations, options.max_num_observations_per_image * reconstruction->NumImages());
  std::unique_ptr<Joint> joint = build(max_solve_observations);
  log_solve(joint->problem->Solve(free_pp, options.max_num_iterations), free_pp, "");
  write_back(joint.get());
  if (options.max_reprojection_error > 0) {
    const size_t removed = FilterObservations(options.max_reprojection_error, reconstruction, &s.num_deleted_points);
    s.num_filtered_observations += removed;
    // Without removals a second solve would start where the first ended.
    if (removed > 0 && reconstruction->NumPoints3D() > 0) {
      joint.reset();
      joint = build(max_solve_observations);
      log_solve(joint->problem->Solve(free_pp, options.max_num_iterations), free_pp, "");
      write_back(joint.get());
    }
  }
  if (options.principal_point == PrincipalPointMode::kAuto && reconstruction->NumPoints3D() > 0) {
    // Likelihood-ratio test at the converged fixed-centre solution: the
    // principal point stays free only when freeing it lowers the cost far
    // beyond what 2 extra parameters per camera fit out of pure noise (the
    // noise variance is estimated from the residuals themselves). The test
    // solve continues the last problem, stopped as soon as the decision is
    // clear (PrincipalPointTestCallback); the model is left as it is unless
    // the principal point is kept, and then the same solve converges.
    // A joint solve that is itself a subset (max_solve_observations) is continued
    // as it is (write_back leaves it at its optimum). On larger problems the
    // test runs on a point subset, first re-converged with the centre fixed (a subset alone fits the poses a little better than the
    // whole, which must not count for the principal point); the full solve
    // with the principal point free follows only when it is kept.
    const bool subset = options.principal_point_test_observations <
                        std::min(max_solve_observations, reconstruction->ComputeNumObservations());
    const double threshold = options.principal_point_min_statistic * reconstruction->NumCameras();
    if (subset) {
      joint.reset();
      joint = build(options.principal_point_test_observations);
      log_solve(joint->problem->Solve(false, options.max_num_iterations), false, " (test subset)");
    } else if (!last_solve_converged && s.num_points_in_solve < reconstruction->NumPoints3D()) {
      // A continued solve still converging would credit its progress to the
      // principal point (a statistic far above its converged value): converge
      // it with the centre fixed first, and keep that (a whole solve, as on
      // small scenes, is continued as it is).
      log_solve(joint->problem->Solve(false, options.max_num_iterations), false, " (converging for the test)");
      write_back(joint.get());
    }
    PrincipalPointTestCallback callback(threshold, joint->problem->num_residuals());
    const ceres::Solver::Summary free = joint->problem->Solve(true, options.max_num_iterations, &callback);
    log_solve(free, true, subset ? " (test subset)" : " (test)");
    const double sigma2 = 2.0 * free.final_cost / std::max(1, free.num_residuals);
    const double statistic = sigma2 > 0 ? 2.0 * (free.initial_cost - free.final_cost) / sigma2 : 0.0;
    s.principal_point_statistic = statistic;
    s.principal_point_refined = statistic > threshold;
    LOG(INFO) << "Bundle adjustment: freeing the principal point lowers the cost by " << statistic
              << " noise variances (needed: " << threshold
              << "): " << (s.principal_point_refined ? "kept" : "reverted to the fixed centre");
    if (s.principal_point_refined) {
      if (subset) {
        joint.reset();
        joint = build(max_solve_observations);
      }
      log_solve(joint->problem->Solve(true, options.max_num_iterations), true, "");
      write_back(joint.get());
    }
  } else {
    s.principal_point_refined = free_pp;
  }
  joint.reset();
  s.final_mean_error = UpdatePointErrors(reconstruction);
  s.num_points = reconstruction->NumPoints3D();
  s.num_observations = reconstruction->ComputeNumObservations();
  s.seconds = timer.ElapsedSeconds();
}

}  // namespace salientgs
