// Initial Gaussians (3DGS-MCMC, gaussian_splatting.md §1.2): one per sparse
// point, isotropic scale init_scale x the RMS distance to its 3 nearest
// neighbours, identity rotation, opacity init_opacity, DC colour from the
// point colour. Without points: a random cloud in a cube around the cameras.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gs_trainer/render/backend.h"
#include "gs_trainer/scene/training_scene.h"

namespace salientgs {

struct GaussianInitOptions {
  int sh_degree = 3;
  double init_opacity = 0.5;
  double init_scale = 0.1;
  int64_t max_count = 1500000;  // points beyond this are subsampled
  int random_count = 100000;
  double random_extent = 3.0;   // half-size of the random cube in scene extents
  // Keep random points seen by at least this fraction of (up to 16) training
  // views; 0 = the plain cube of vanilla 3DGS-MCMC.
  double random_visible_fraction = 0.5;
  uint64_t seed = 0;
};

// Mean squared distance of every point to its k nearest other points (exact,
// kd-tree), clamped below at 1e-7 as 3DGS's simple-knn.
std::vector<double> MeanSquaredKnnDistances(const std::vector<Eigen::Vector3d>& points, int k = 3);

GaussianParams InitializeGaussians(const TrainingScene& scene, const GaussianInitOptions& options);
// The same from explicit points and colours in [0,1].
GaussianParams GaussiansFromPoints(const std::vector<Eigen::Vector3d>& points,
                                   const std::vector<Eigen::Vector3f>& colors,
                                   const GaussianInitOptions& options);

}  // namespace salientgs
