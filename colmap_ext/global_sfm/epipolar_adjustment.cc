#include "colmap_ext/global_sfm/epipolar_adjustment.h"

#include <algorithm>
#include <array>
#include <functional>
#include <cmath>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <omp.h>

#include <Eigen/Eigenvalues>

#include "colmap_ext/global_sfm/pair_reductions.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"
#include "cuda/include/gs_cuda/sfm_math.h"

namespace salientgs {

bool EpipolarAdjustmentOptions::Check() const {
  CHECK_OPTION_GE(num_irls_steps, 1);
  for (double thr : prune_thresholds) CHECK_OPTION_GT(thr, 0.0);
  CHECK_OPTION_GT(irls_epsilon, 0.0);
  CHECK_OPTION_GE(max_num_iterations, 1);
  CHECK_OPTION_GT(function_tolerance, 0.0);
  CHECK_OPTION_GE(pruning_round_function_tolerance, function_tolerance);
  CHECK_OPTION_GE(max_num_images_direct_solver, 2);
  CHECK_OPTION_GT(max_direct_solver_coupling, 0.0);
  CHECK_OPTION_GE(max_num_pairs_per_image, 0);
  CHECK_OPTION_ENUM(device);
  return true;
}

namespace {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;

// Normalised vec(F), F = D2 [R2 (c1 - c2)]x R2 R1^T D1, D = diag(g, g, 1).
template <typename T>
void NormalizedF(const T* q1, const T* c1, const T* q2, const T* c2, const T* g1, const T* g2, T* f) {
  T R1[9], R2[9];
  ceres::QuaternionToRotation(q1, R1);
  ceres::QuaternionToRotation(q2, R2);
  T d[3] = {c1[0] - c2[0], c1[1] - c2[1], c1[2] - c2[2]};
  T t[3];
  for (int r = 0; r < 3; ++r) t[r] = R2[3 * r] * d[0] + R2[3 * r + 1] * d[1] + R2[3 * r + 2] * d[2];
  T R[9];  // R2 R1^T
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R[3 * r + c] = R2[3 * r] * R1[3 * c] + R2[3 * r + 1] * R1[3 * c + 1] + R2[3 * r + 2] * R1[3 * c + 2];
  const T tx[9] = {T(0), -t[2], t[1], t[2], T(0), -t[0], -t[1], t[0], T(0)};
  const T d1[3] = {g1[0], g1[0], T(1)};
  const T d2[3] = {g2[0], g2[0], T(1)};
  T norm2 = T(0);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const T e = tx[3 * r] * R[c] + tx[3 * r + 1] * R[3 + c] + tx[3 * r + 2] * R[6 + c];
      f[3 * r + c] = d2[r] * e * d1[c];
      norm2 += f[3 * r + c] * f[3 * r + c];
    }
  }
  const T inv = T(1) / (sqrt(norm2) + T(1e-8));
  for (int k = 0; k < 9; ++k) f[k] *= inv;
}

// Residual B f with W = B^T B: |B f|^2 = f^T W f.
struct EpipolarFormCost {
  explicit EpipolarFormCost(const Matrix9d& B) : B_(B) {}
  template <typename T>
  void Residual(const T* f, T* r) const {
    for (int a = 0; a < 9; ++a) {
      r[a] = T(0);
      for (int b = 0; b < 9; ++b) r[a] += B_(a, b) * f[b];
    }
  }
  Matrix9d B_;
};

struct TwoGroupCost : EpipolarFormCost {
  using EpipolarFormCost::EpipolarFormCost;
  template <typename T>
  bool operator()(const T* q1, const T* c1, const T* q2, const T* c2, const T* g1, const T* g2, T* r) const {
    T f[9];
    NormalizedF(q1, c1, q2, c2, g1, g2, f);
    Residual(f, r);
    return true;
  }
};

struct OneGroupCost : EpipolarFormCost {
  using EpipolarFormCost::EpipolarFormCost;
  template <typename T>
  bool operator()(const T* q1, const T* c1, const T* q2, const T* c2, const T* g, T* r) const {
    T f[9];
    NormalizedF(q1, c1, q2, c2, g, g, f);
    Residual(f, r);
    return true;
  }
};

struct Parameters {
  std::vector<std::array<double, 4>> quaternions;  // (w, x, y, z), world to camera
  std::vector<Eigen::Vector3d> centers;
  std::vector<double> inverse_focal_scales;  // per group, g = f_stage2 / f
};

Vector9d CurrentF(const Parameters& x, const ViewGraph& graph, const ImagePair& pair) {
  const int i1 = pair.image_idx1, i2 = pair.image_idx2;
  Vector9d f;
  NormalizedF(x.quaternions[i1].data(), x.centers[i1].data(), x.quaternions[i2].data(), x.centers[i2].data(),
              &x.inverse_focal_scales[graph.images[i1].group], &x.inverse_focal_scales[graph.images[i2].group],
              f.data());
  return f;
}

// W (its 45 lower entries, PairReducer::EpipolarForms) factored into B, W = B^T B.
Matrix9d FactorForm(const double* lower) {
  const Eigen::SelfAdjointEigenSolver<Matrix9d> eig(FormToMatrix<9>(lower));
  const Vector9d sqrt_lambda = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return sqrt_lambda.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

void RunEpipolarAdjustment(const EpipolarAdjustmentOptions& options,
                           const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph,
                           EpipolarAdjustmentSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper epipolar adjustment options");
  EpipolarAdjustmentSummary local;
  EpipolarAdjustmentSummary& s = summary ? *summary : local;
  s = EpipolarAdjustmentSummary();
  const int n = static_cast<int>(graph->images.size());
  const int num_threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();

  std::vector<int> pairs;
  for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
    const ImagePair& pair = graph->pairs[p];
    if (pair.valid_translation && graph->images[pair.image_idx1].registered && graph->images[pair.image_idx2].registered) {
      pairs.push_back(p);
    }
  }
  {
    std::vector<size_t> scores;
    for (int p : pairs) {
      const auto& active = graph->pairs[p].match_active;
      scores.push_back(static_cast<size_t>(std::count(active.begin(), active.end(), 1)));
    }
    pairs = SelectStrongestPairsPerImage(*graph, pairs, scores, options.max_num_pairs_per_image);
  }
  s.num_pairs = static_cast<int>(pairs.size());
  if (pairs.empty()) return;
  {
    std::vector<std::pair<int, int>> edges;
    for (int p : pairs) edges.emplace_back(graph->pairs[p].image_idx1, graph->pairs[p].image_idx2);
    s.coupling = CholeskyCoupling(n, edges);
  }
  s.used_direct_solver = graph->NumRegistered() <= options.max_num_images_direct_solver &&
                         s.coupling <= options.max_direct_solver_coupling;

  Parameters x;
  x.quaternions.resize(n);
  x.centers.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond q(graph->images[i].rotation);
    x.quaternions[i] = {q.w(), q.x(), q.y(), q.z()};
    x.centers[i] = graph->images[i].center;
  }
  x.inverse_focal_scales.assign(graph->groups.size(), 1.0);

  // Gauge: the first image of the strongest pair is fixed, and along the
  // baseline to its partner one centre coordinate is fixed (the scale).
  int best_pair = pairs[0];
  for (int p : pairs) {
    if (graph->pairs[p].matches.size() > graph->pairs[best_pair].matches.size()) best_pair = p;
  }
  const int anchor = graph->pairs[best_pair].image_idx1;
  const int scale_image = graph->pairs[best_pair].image_idx2;
  int scale_axis = 0;
  (x.centers[scale_image] - x.centers[anchor]).cwiseAbs().maxCoeff(&scale_axis);

  // The matches of the pairs in flat arrays, on the device when there is one.
  const PairMatchSet set = GatherPairMatches(bearings, *graph, pairs);
  const PairReducer reducer(set, UseCudaForSfm(options.device));
  // Original inlier masks (stage 6), then the current active masks.
  std::vector<uint8_t> original(set.NumMatches());
  for (size_t q = 0; q < pairs.size(); ++q) {
    const auto& mask = graph->pairs[pairs[q]].match_active;
    std::copy(mask.begin(), mask.end(), original.begin() + set.offsets[q]);
  }
  std::vector<uint8_t> active = original;
  const int num_pairs = static_cast<int>(pairs.size());
  // Current normalised F of every pair, [P, 9].
  std::vector<double> f(9 * pairs.size());
  auto update_f = [&]() {
#pragma omp parallel for schedule(static)
    for (int q = 0; q < num_pairs; ++q) {
      Eigen::Map<Vector9d> fq(&f[9 * q]);
      fq = CurrentF(x, *graph, graph->pairs[pairs[q]]);
    }
  };
  std::vector<double> lower_forms;
  std::vector<int64_t> counts;

  const int num_rounds = static_cast<int>(options.prune_thresholds.size()) + 1;
  std::vector<Matrix9d> forms(pairs.size());
  std::vector<char> has_form(pairs.size());
  for (int round = 0; round < num_rounds; ++round) {
    const bool least_squares = options.final_round_least_squares && round + 1 == num_rounds;
    for (int step = 0; step < (least_squares ? 1 : options.num_irls_steps); ++step) {
      Timer build_timer;
      update_f();
      reducer.EpipolarForms(f, active, least_squares, options.irls_epsilon, &lower_forms, &counts);
      size_t total_active = 0;
#pragma omp parallel for schedule(dynamic, 8) reduction(+ : total_active)
      for (int q = 0; q < num_pairs; ++q) {
        has_form[q] = counts[q] > 0;
        if (has_form[q]) forms[q] = FactorForm(&lower_forms[static_cast<size_t>(sfm_math::kNumEpipolarFormEntries) * q]);
        total_active += static_cast<size_t>(counts[q]);
      }
      s.num_active_matches = total_active;
      s.build_seconds += build_timer.ElapsedSeconds();

      Timer solve_timer;
      ceres::Problem problem;
      for (size_t q = 0; q < pairs.size(); ++q) {
        if (!has_form[q]) continue;
        const ImagePair& pair = graph->pairs[pairs[q]];
        const int i1 = pair.image_idx1, i2 = pair.image_idx2;
        const int g1 = graph->images[i1].group, g2 = graph->images[i2].group;
        double* q1 = x.quaternions[i1].data();
        double* q2 = x.quaternions[i2].data();
        if (g1 == g2) {
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<OneGroupCost, 9, 4, 3, 4, 3, 1>(new OneGroupCost(forms[q])),
                                   nullptr, q1, x.centers[i1].data(), q2, x.centers[i2].data(),
                                   &x.inverse_focal_scales[g1]);
        } else {
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<TwoGroupCost, 9, 4, 3, 4, 3, 1, 1>(new TwoGroupCost(forms[q])), nullptr,
              q1, x.centers[i1].data(), q2, x.centers[i2].data(), &x.inverse_focal_scales[g1],
              &x.inverse_focal_scales[g2]);
        }
      }
      for (int i = 0; i < n; ++i) {
        if (problem.HasParameterBlock(x.quaternions[i].data())) {
          problem.SetManifold(x.quaternions[i].data(), new ceres::QuaternionManifold);
        }
      }
      if (problem.HasParameterBlock(x.quaternions[anchor].data())) {
        problem.SetParameterBlockConstant(x.quaternions[anchor].data());
        problem.SetParameterBlockConstant(x.centers[anchor].data());
      }
      if (problem.HasParameterBlock(x.centers[scale_image].data())) {
        problem.SetManifold(x.centers[scale_image].data(), new ceres::SubsetManifold(3, {scale_axis}));
      }
      for (size_t g = 0; g < graph->groups.size(); ++g) {
        double* block = &x.inverse_focal_scales[g];
        if (!problem.HasParameterBlock(block)) continue;
        const bool refine = options.refine_focal_length &&
                            (!graph->groups[g].has_prior_focal_length || options.refine_prior_focal_length);
        if (!refine) problem.SetParameterBlockConstant(block);
        else problem.SetParameterLowerBound(block, 0, 0.2);
      }
      ceres::Solver::Options solver_options;
      solver_options.linear_solver_type = s.used_direct_solver ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::CGNR;
      solver_options.preconditioner_type = ceres::JACOBI;
      solver_options.max_num_iterations = options.max_num_iterations;
      solver_options.num_threads = num_threads;
      solver_options.function_tolerance =
          round + 1 < num_rounds ? options.pruning_round_function_tolerance : options.function_tolerance;
      solver_options.parameter_tolerance = 1e-10;
      solver_options.logging_type = ceres::SILENT;
      std::string error;
      THROW_CHECK_MSG(solver_options.IsValid(&error), "epipolar adjustment: " << error);
      ceres::Solver::Summary solver_summary;
      ceres::Solve(solver_options, &problem, &solver_summary);
      if (round == 0 && step == 0) s.initial_cost = solver_summary.initial_cost;
      s.final_cost = solver_summary.final_cost;
      s.num_lm_iterations += static_cast<int>(solver_summary.iterations.size());
      s.solve_seconds += solve_timer.ElapsedSeconds();
    }
    if (round + 1 == num_rounds) break;
    // Pruning re-filters the stage-6 inliers (not cumulative).
    update_f();
    reducer.EpipolarPrune(f, original, options.prune_thresholds[round], &active);
  }
  for (int i = 0; i < n; ++i) {
    const auto& q = x.quaternions[i];
    graph->images[i].rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    graph->images[i].center = x.centers[i];
  }
  for (size_t g = 0; g < graph->groups.size(); ++g) graph->groups[g].focal_length /= x.inverse_focal_scales[g];
  for (size_t q = 0; q < pairs.size(); ++q) {
    auto& mask = graph->pairs[pairs[q]].match_active;
    std::copy(active.begin() + set.offsets[q], active.begin() + set.offsets[q + 1], mask.begin());
  }
  s.used_cuda = reducer.UsesCuda();
}

}  // namespace salientgs
