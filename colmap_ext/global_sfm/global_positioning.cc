#include "colmap_ext/global_sfm/global_positioning.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <ceres/ceres.h>
#include <omp.h>

#include "colmap_ext/global_sfm/bata_cost.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool GlobalPositioningOptions::Check() const {
  CHECK_OPTION_GE(min_track_size, 2);
  CHECK_OPTION_GE(max_num_tracks_per_image, 0);
  CHECK_OPTION_GT(loss_scale, 0.0);
  CHECK_OPTION_GE(max_num_iterations, 1);
  CHECK_OPTION_GT(function_tolerance, 0.0);
  return true;
}

namespace {

// The tracks the solve uses: at least min_track_size registered observations,
// and among each image's tracks its longest max_num_tracks_per_image (a track
// stays when any of its images keeps it).
std::vector<int> SelectTracks(const GlobalPositioningOptions& options, const Tracks& tracks, const ViewGraph& graph) {
  const int num_tracks = static_cast<int>(tracks.NumTracks());
  std::vector<int> length(num_tracks, 0);
  for (int t = 0; t < num_tracks; ++t) {
    for (size_t o = tracks.offsets[t]; o < tracks.offsets[t + 1]; ++o) {
      length[t] += graph.images[tracks.observations[o].image_idx].registered ? 1 : 0;
    }
  }
  std::vector<char> keep(num_tracks, 0);
  if (options.max_num_tracks_per_image == 0) {
    for (int t = 0; t < num_tracks; ++t) keep[t] = length[t] >= options.min_track_size;
  } else {
    std::vector<std::vector<int>> of_image(graph.images.size());
    for (int t = 0; t < num_tracks; ++t) {
      if (length[t] < options.min_track_size) continue;
      for (size_t o = tracks.offsets[t]; o < tracks.offsets[t + 1]; ++o) {
        of_image[tracks.observations[o].image_idx].push_back(t);
      }
    }
    for (std::vector<int>& list : of_image) {
      const size_t k = std::min<size_t>(list.size(), options.max_num_tracks_per_image);
      // Longest first; ties by track index, so the choice does not depend on the sort.
      std::partial_sort(list.begin(), list.begin() + k, list.end(),
                        [&](int a, int b) { return length[a] != length[b] ? length[a] > length[b] : a < b; });
      for (size_t q = 0; q < k; ++q) keep[list[q]] = 1;
    }
  }
  std::vector<int> selected;
  for (int t = 0; t < num_tracks; ++t) {
    if (keep[t]) selected.push_back(t);
  }
  return selected;
}

}  // namespace

bool PositionFromPoints(const GlobalPositioningOptions& options, const Tracks& tracks,
                        const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph,
                        GlobalPositioningSummary* summary, bool start_from_current_centers) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper global positioning options");
  GlobalPositioningSummary local;
  GlobalPositioningSummary& s = summary ? *summary : local;
  s = GlobalPositioningSummary();
  const std::vector<int> selected = SelectTracks(options, tracks, *graph);
  const int n = static_cast<int>(graph->images.size());
  std::vector<char> observed(n, 0);
  for (int t : selected) {
    for (size_t o = tracks.offsets[t]; o < tracks.offsets[t + 1]; ++o) {
      const int i = tracks.observations[o].image_idx;
      if (graph->images[i].registered) observed[i] = 1;
    }
  }
  s.num_tracks = static_cast<int>(selected.size());
  s.num_images = static_cast<int>(std::count(observed.begin(), observed.end(), 1));
  if (s.num_images < 2) return false;

  // Starts drawn in a fixed order: centres by image index, then points by track.
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<Eigen::Vector3d> centers(n), points(selected.size());
  for (Eigen::Vector3d& c : centers) c = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
  for (Eigen::Vector3d& X : points) X = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
  if (start_from_current_centers) {
    // Each point on the ray of its first observation, at the centres' typical spread.
    std::vector<double> spread;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      centers[i] = graph->images[i].center;
      if (observed[i]) mean += centers[i] / s.num_images;
    }
    for (int i = 0; i < n; ++i) {
      if (observed[i]) spread.push_back((centers[i] - mean).norm());
    }
    std::nth_element(spread.begin(), spread.begin() + spread.size() / 2, spread.end());
    const double depth = std::max(spread[spread.size() / 2], 1e-6);
    for (size_t q = 0; q < selected.size(); ++q) {
      for (size_t o = tracks.offsets[selected[q]]; o < tracks.offsets[selected[q] + 1]; ++o) {
        const TrackObservation& obs = tracks.observations[o];
        const SfmImage& image = graph->images[obs.image_idx];
        if (!image.registered) continue;
        points[q] = centers[obs.image_idx] + depth * (image.rotation.transpose() * bearings[obs.image_idx][obs.keypoint_idx]);
        break;
      }
    }
  }
  // Reserved for every observation, so that the scales never move while the problem points at them.
  std::vector<double> scales;
  scales.reserve(tracks.NumObservations());

  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::HuberLoss loss(options.loss_scale);
  ceres::ParameterBlockOrdering* ordering = new ceres::ParameterBlockOrdering;
  for (size_t q = 0; q < selected.size(); ++q) {
    const int t = selected[q];
    for (size_t o = tracks.offsets[t]; o < tracks.offsets[t + 1]; ++o) {
      const TrackObservation& obs = tracks.observations[o];
      const SfmImage& image = graph->images[obs.image_idx];
      if (!image.registered) continue;
      const Eigen::Vector3d v = image.rotation.transpose() * bearings[obs.image_idx][obs.keypoint_idx];
      const double distance = (points[q] - centers[obs.image_idx]).norm();
      scales.push_back(start_from_current_centers && distance > 1e-9 ? 1.0 / distance : 1.0);
      double* scale = &scales.back();
      problem.AddResidualBlock(BataCost::Create(v), &loss, centers[obs.image_idx].data(), points[q].data(),
                               scale);
      problem.SetParameterLowerBound(scale, 0, 1e-5);
      ordering->AddElementToGroup(scale, 0);
      ordering->AddElementToGroup(points[q].data(), 1);
      ordering->AddElementToGroup(centers[obs.image_idx].data(), 1);
    }
  }
  s.num_observations = static_cast<int>(scales.size());
  // Gauge: the first placed centre is fixed; the scale is left to the per-ray scales.
  for (int i = 0; i < n; ++i) {
    if (observed[i]) {
      problem.SetParameterBlockConstant(centers[i].data());
      break;
    }
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
  solver_options.linear_solver_ordering.reset(ordering);
  solver_options.max_num_iterations = options.max_num_iterations;
  solver_options.num_threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.logging_type = ceres::SILENT;
  std::string error;
  THROW_CHECK_MSG(solver_options.IsValid(&error), "global positioning: " << error);
  ceres::Solver::Summary solver_summary;
  ceres::Solve(solver_options, &problem, &solver_summary);
  s.num_iterations = static_cast<int>(solver_summary.iterations.size());
  s.initial_cost = solver_summary.initial_cost;
  s.final_cost = solver_summary.final_cost;
  for (int i = 0; i < n; ++i) {
    SfmImage& image = graph->images[i];
    if (!image.registered) continue;
    if (observed[i]) {
      image.center = centers[i];
    } else {
      image.registered = false;
      ++s.num_images_dropped;
    }
  }
  return true;
}

}  // namespace salientgs
