#include "colmap_ext/global_sfm/translation_averaging.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <ceres/ceres.h>
#include <omp.h>

#include "colmap_ext/global_sfm/bata_cost.h"
#include "colmap_ext/global_sfm/graph_utils.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool TranslationAveragingOptions::Check() const {
  CHECK_OPTION_GE(num_random_starts, 1);
  CHECK_OPTION_GE(max_num_pairs_per_image, 0);
  CHECK_OPTION_GT(loss_scale, 0.0);
  CHECK_OPTION_GE(max_num_iterations, 1);
  CHECK_OPTION_GE(max_num_images_direct_solver, 0);
  CHECK_OPTION_GT(max_angle_error, 0.0);
  CHECK_OPTION_GT(function_tolerance, 0.0);
  CHECK_OPTION_GE(start_function_tolerance, function_tolerance);
  return true;
}

namespace {

// World direction from centre 1 to centre 2: -R_2^T t_12.
Eigen::Vector3d PairDirection(const ViewGraph& graph, const ImagePair& pair) {
  return (-(graph.images[pair.image_idx2].rotation.transpose() * pair.translation)).normalized();
}

double Solve(const TranslationAveragingOptions& options, double function_tolerance, int num_threads,
             const ViewGraph& graph, const std::vector<int>& pairs, std::vector<Eigen::Vector3d>* centers,
             int* num_iterations) {
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::HuberLoss loss(options.loss_scale);
  std::vector<double> scales(pairs.size(), 1.0);
  ceres::ParameterBlockOrdering* ordering = new ceres::ParameterBlockOrdering;
  for (size_t q = 0; q < pairs.size(); ++q) {
    const ImagePair& pair = graph.pairs[pairs[q]];
    double* c1 = (*centers)[pair.image_idx1].data();
    double* c2 = (*centers)[pair.image_idx2].data();
    const Eigen::Vector3d u = PairDirection(graph, pair);
    // A start for s that matches the current centres.
    const double d = ((*centers)[pair.image_idx2] - (*centers)[pair.image_idx1]).norm();
    scales[q] = d > 1e-9 ? 1.0 / d : 1.0;
    problem.AddResidualBlock(BataCost::Create(u), &loss, c1, c2, &scales[q]);
    problem.SetParameterLowerBound(&scales[q], 0, 1e-5);
    ordering->AddElementToGroup(&scales[q], 0);
    ordering->AddElementToGroup(c1, 1);
    ordering->AddElementToGroup(c2, 1);
  }
  // Gauge: the first centre is fixed (scale is left to the per-pair scales).
  for (size_t i = 0; i < centers->size(); ++i) {
    if (graph.images[i].registered && problem.HasParameterBlock((*centers)[i].data())) {
      problem.SetParameterBlockConstant((*centers)[i].data());
      break;
    }
  }
  ceres::Solver::Options solver_options;
  const int num_images = static_cast<int>(std::count_if(graph.images.begin(), graph.images.end(),
                                                        [](const auto& image) { return image.registered; }));
  if (num_images > options.max_num_images_direct_solver) {
    solver_options.linear_solver_type = ceres::ITERATIVE_SCHUR;
    solver_options.preconditioner_type = ceres::SCHUR_JACOBI;
  } else {
    solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
  }
  solver_options.linear_solver_ordering.reset(ordering);
  solver_options.max_num_iterations = options.max_num_iterations;
  solver_options.num_threads = num_threads;
  solver_options.function_tolerance = function_tolerance;
  solver_options.logging_type = ceres::SILENT;
  std::string error;
  THROW_CHECK_MSG(solver_options.IsValid(&error), "translation averaging: " << error);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  *num_iterations += static_cast<int>(summary.iterations.size());
  return summary.final_cost;
}

}  // namespace

bool AverageTranslations(const TranslationAveragingOptions& options, ViewGraph* graph,
                         TranslationAveragingSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper translation averaging options");
  TranslationAveragingSummary local;
  TranslationAveragingSummary& s = summary ? *summary : local;
  s = TranslationAveragingSummary();
  std::vector<int> pairs;
  for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
    const ImagePair& pair = graph->pairs[p];
    if (pair.valid_translation && graph->images[pair.image_idx1].registered &&
        graph->images[pair.image_idx2].registered) {
      pairs.push_back(p);
    }
  }
  if (pairs.empty()) return false;
  {
    std::vector<size_t> scores;
    for (int p : pairs) {
      const auto& active = graph->pairs[p].match_active;
      scores.push_back(static_cast<size_t>(std::count(active.begin(), active.end(), 1)));
    }
    pairs = SelectStrongestPairsPerImage(*graph, pairs, scores, options.max_num_pairs_per_image);
  }
  const int n = static_cast<int>(graph->images.size());
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const int num_threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
  // The starts are drawn in order (the same starts for any thread count) and
  // solved side by side, one thread each: the sparse factorisation of a solve
  // is sequential, so parallel solves keep the cores busier than one solve on
  // all of them.
  const int num_starts = options.num_random_starts;
  std::vector<std::vector<Eigen::Vector3d>> starts(num_starts, std::vector<Eigen::Vector3d>(n));
  for (auto& centers : starts) {
    for (auto& c : centers) c = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
  }
  const int num_parallel = std::max(1, std::min(num_threads, num_starts));
  std::vector<double> costs(num_starts);
  std::vector<int> iterations(num_starts, 0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(num_parallel)
  for (int start = 0; start < num_starts; ++start) {
    costs[start] = Solve(options, options.start_function_tolerance, std::max(1, num_threads / num_parallel), *graph,
                         pairs, &starts[start], &iterations[start]);
  }
  for (int start = 0; start < num_starts; ++start) {
    s.num_iterations += iterations[start];
    if (s.best_start < 0 || costs[start] < s.best_cost) {
      s.best_start = start;
      s.best_cost = costs[start];
    }
  }
  std::vector<Eigen::Vector3d> best = std::move(starts[s.best_start]);
  // Drop pairs that disagree with the solution, then solve once more from it.
  const double max_cos = std::cos(options.max_angle_error * M_PI / 180.0);
  std::vector<int> kept;
  for (int p : pairs) {
    const ImagePair& pair = graph->pairs[p];
    const Eigen::Vector3d d = best[pair.image_idx2] - best[pair.image_idx1];
    if (d.norm() > 0 && d.normalized().dot(PairDirection(*graph, pair)) >= max_cos) {
      kept.push_back(p);
    } else {
      graph->pairs[p].valid_translation = false;
    }
  }
  s.num_pairs_dropped = static_cast<int>(pairs.size() - kept.size());
  s.num_pairs_used = static_cast<int>(kept.size());
  if (kept.empty()) return false;
  // Images whose pairs were all dropped leave the reconstruction.
  std::vector<std::pair<int, int>> edges;
  std::vector<char> active(n), component;
  for (int p : kept) edges.emplace_back(graph->pairs[p].image_idx1, graph->pairs[p].image_idx2);
  for (int i = 0; i < n; ++i) active[i] = graph->images[i].registered;
  LargestComponent(n, edges, active, &component);
  std::vector<int> connected;
  for (int p : kept) {
    if (component[graph->pairs[p].image_idx1] && component[graph->pairs[p].image_idx2]) {
      connected.push_back(p);
    } else {
      graph->pairs[p].valid_translation = false;
    }
  }
  for (int i = 0; i < n; ++i) {
    if (graph->images[i].registered && !component[i]) {
      graph->images[i].registered = false;
      ++s.num_images_dropped;
    }
  }
  s.num_pairs_used = static_cast<int>(connected.size());
  Solve(options, options.function_tolerance, num_threads, *graph, connected, &best, &s.num_iterations);
  for (int i = 0; i < n; ++i) {
    if (graph->images[i].registered) graph->images[i].center = best[i];
  }
  return true;
}

}  // namespace salientgs
