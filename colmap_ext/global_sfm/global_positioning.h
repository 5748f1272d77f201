// Stage 7, from points: camera centres and track points at once from the
// camera-to-point rays, with the rotations fixed (the global positioning of
// GLOMAP, Pan et al. 2024). Each observation of a track gives the world ray
// v = R_i^T x of its bearing x, and the bilinear BATA residual
// v - s (X - c_i) (s > 0 a per-observation scale, robust loss) ties the
// centre to the point; random starts, as in the pair-direction averaging.
// Where pair directions are poorly determined (short baselines, narrow
// fields of view, near-planar scenes: their translations trade against the
// rotation), every ray still points at its point.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "colmap_ext/global_sfm/tracks.h"
#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

struct GlobalPositioningOptions {
  // Tracks with observations in at least this many registered images.
  int min_track_size = 3;
  // Each image keeps at most this many of its longest tracks (0 = all), which
  // bounds the problem on large scenes: a few hundred rays per image place it.
  int max_num_tracks_per_image = 500;
  double loss_scale = 0.1;  // Huber scale on the unit-ray residual
  int max_num_iterations = 200;
  double function_tolerance = 1e-6;
  // Centres and points start uniformly in [-1, 1]^3, unless the solve starts
  // from the images' current centres (then each point starts on its first ray).
  int seed = 0;
  int num_threads = -1;  // -1 = all OpenMP threads

  bool Check() const;
};

struct GlobalPositioningSummary {
  int num_tracks = 0;
  int num_observations = 0;
  int num_images = 0;          // placed (registered and observing a kept track)
  int num_images_dropped = 0;  // registered but observing no kept track
  int num_iterations = 0;
  double initial_cost = 0;
  double final_cost = 0;
};

// Sets image.center of the registered images that observe a kept track and
// unregisters the others (bearings as ComputeBearings). Returns false when
// fewer than two images can be placed.
bool PositionFromPoints(const GlobalPositioningOptions& options, const Tracks& tracks,
                        const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph,
                        GlobalPositioningSummary* summary, bool start_from_current_centers = false);

}  // namespace salientgs
