#include "colmap_ext/global_sfm/relative_translation.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/global_sfm/graph_utils.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool RelativeTranslationOptions::Check() const {
  CHECK_OPTION_GT(max_epipolar_error, 0.0);
  CHECK_OPTION_GE(min_ray_angle, 0.0);
  CHECK_OPTION_GE(min_num_inliers, 2);
  CHECK_OPTION_GE(min_degree, 1);
  CHECK_OPTION_GE(num_irls_iterations, 0);
  CHECK_OPTION_GE(max_num_fit_matches, 10);
  return true;
}

namespace {

void EstimatePairTranslation(const RelativeTranslationOptions& options,
                             const std::vector<std::vector<Eigen::Vector3d>>& bearings, const ViewGraph& graph,
                             ImagePair* pair) {
  const int i1 = pair->image_idx1, i2 = pair->image_idx2;
  const Eigen::Matrix3d R = graph.images[i2].rotation * graph.images[i1].rotation.transpose();
  const double min_sin = std::sin(options.min_ray_angle * M_PI / 180.0);
  std::vector<Eigen::Vector3d> m;
  std::vector<int> idx;
  for (size_t k = 0; k < pair->matches.size(); ++k) {
    if (!pair->match_active[k]) continue;
    m.push_back((R * bearings[i1][pair->matches[k](0)]).cross(bearings[i2][pair->matches[k](1)]));
    idx.push_back(static_cast<int>(k));
  }
  pair->valid_translation = false;
  if (m.size() < static_cast<size_t>(options.min_num_inliers)) return;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  const size_t stride = std::max<size_t>(1, m.size() / options.max_num_fit_matches);
  for (int it = 0; it <= options.num_irls_iterations; ++it) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    for (size_t q = 0; q < m.size(); q += stride) {
      const Eigen::Vector3d& mk = m[q];
      // Low-parallax matches carry no direction information: they do not vote.
      if (mk.norm() < min_sin) continue;
      const double w = it == 0 ? 1.0 : 1.0 / (std::abs(t.dot(mk)) + 1e-4);
      A += w * mk * mk.transpose();
    }
    t = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(A).eigenvectors().col(0).normalized();
  }
  // Sign: cheirality majority of the low-error voting matches.
  int positive = 0, negative = 0;
  for (size_t q = 0; q < m.size(); ++q) {
    if (m[q].norm() < min_sin || std::abs(t.dot(m[q])) >= options.max_epipolar_error) continue;
    const Eigen::Vector3d r1 = R * bearings[i1][pair->matches[idx[q]](0)];
    const Eigen::Vector3d& r2 = bearings[i2][pair->matches[idx[q]](1)];
    if (RaysCheiral(r1, r2, t)) ++positive;
    if (RaysCheiral(r1, r2, -t)) ++negative;
  }
  if (negative > positive) t = -t;
  int support = 0;
  for (size_t q = 0; q < m.size(); ++q) {
    const bool low = std::abs(t.dot(m[q])) < options.max_epipolar_error;
    const bool small = m[q].norm() < min_sin;
    const Eigen::Vector3d r1 = R * bearings[i1][pair->matches[idx[q]](0)];
    const bool cheiral = RaysCheiral(r1, bearings[i2][pair->matches[idx[q]](1)], t);
    pair->match_active[idx[q]] = low && (cheiral || small);
    support += (low && !small && cheiral) ? 1 : 0;
  }
  pair->translation = t;
  pair->valid_translation = support >= options.min_num_inliers;
}

}  // namespace

void EstimateRelativeTranslations(const RelativeTranslationOptions& options,
                                  const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph,
                                  RelativeTranslationSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper relative translation options");
  RelativeTranslationSummary local;
  RelativeTranslationSummary& s = summary ? *summary : local;
  s = RelativeTranslationSummary();
  const int n = static_cast<int>(graph->images.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
    ImagePair& pair = graph->pairs[p];
    if (graph->images[pair.image_idx1].registered && graph->images[pair.image_idx2].registered) {
      EstimatePairTranslation(options, bearings, *graph, &pair);
    } else {
      pair.valid_translation = false;
    }
  }
  // Degree pruning, then the largest connected component.
  const int before = graph->NumRegistered();
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<int> degree(n, 0);
    for (const ImagePair& pair : graph->pairs) {
      if (pair.valid_translation && graph->images[pair.image_idx1].registered &&
          graph->images[pair.image_idx2].registered) {
        ++degree[pair.image_idx1];
        ++degree[pair.image_idx2];
      }
    }
    for (int i = 0; i < n; ++i) {
      if (graph->images[i].registered && degree[i] < options.min_degree) {
        graph->images[i].registered = false;
        changed = true;
      }
    }
  }
  std::vector<std::pair<int, int>> edges;
  std::vector<char> active(n), component;
  for (const ImagePair& pair : graph->pairs) {
    if (pair.valid_translation) edges.emplace_back(pair.image_idx1, pair.image_idx2);
  }
  for (int i = 0; i < n; ++i) active[i] = graph->images[i].registered;
  LargestComponent(n, edges, active, &component);
  for (int i = 0; i < n; ++i) graph->images[i].registered = component[i];
  for (ImagePair& pair : graph->pairs) {
    if (!component[pair.image_idx1] || !component[pair.image_idx2]) pair.valid_translation = false;
    s.num_valid_pairs += pair.valid_translation ? 1 : 0;
  }
  s.num_images_dropped = before - graph->NumRegistered();
}

}  // namespace salientgs
