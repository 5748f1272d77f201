#include "colmap_ext/global_sfm/relative_translation.h"

#include <algorithm>
#include <cmath>


#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/global_sfm/graph_utils.h"
#include "colmap_ext/global_sfm/pair_reductions.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool RelativeTranslationOptions::Check() const {
  CHECK_OPTION_GT(max_epipolar_error, 0.0);
  CHECK_OPTION_GE(min_ray_angle, 0.0);
  CHECK_OPTION_GE(min_num_inliers, 2);
  CHECK_OPTION_GE(min_degree, 1);
  CHECK_OPTION_GE(num_irls_iterations, 0);
  CHECK_OPTION_GE(max_num_fit_matches, 10);
  CHECK_OPTION_GE(max_num_pairs_per_image, 0);
  CHECK_OPTION_GE(min_num_valid_pairs_per_image, 0);
  CHECK_OPTION_ENUM(device);
  return true;
}

namespace {

// With R fixed every active match gives t . m_k = 0 (m_k = R_12 x1 x x2): IRLS
// on |t . m_k| (the smallest eigenvector of the weighted 3x3 form), then the
// cheirality sign vote and the inlier masks, batched over all pairs (the
// per-pair reductions run on the device when there is one).
void EstimatePairTranslations(const RelativeTranslationOptions& options,
                              const std::vector<std::vector<Eigen::Vector3d>>& bearings, const std::vector<int>& pairs,
                              ViewGraph* graph) {
  if (pairs.empty()) return;
  const PairMatchSet set = GatherPairMatches(bearings, *graph, pairs);
  const PairReducer reducer(set, UseCudaForSfm(options.device));
  const int num_pairs = static_cast<int>(pairs.size());
  const double min_sin = std::sin(options.min_ray_angle * M_PI / 180.0);
  std::vector<uint8_t> active(set.NumMatches()), fit(set.NumMatches(), 0);
  std::vector<double> R(9 * pairs.size()), t;
#pragma omp parallel for schedule(dynamic, 16)
  for (int q = 0; q < num_pairs; ++q) {
    const ImagePair& pair = graph->pairs[pairs[q]];
    std::copy(pair.match_active.begin(), pair.match_active.end(), active.begin() + set.offsets[q]);
    // The direction is fitted on an even stride of the active matches.
    const auto num_active = std::count(pair.match_active.begin(), pair.match_active.end(), 1);
    const size_t stride = std::max<size_t>(1, static_cast<size_t>(num_active) / options.max_num_fit_matches);
    size_t rank = 0;
    for (size_t k = 0; k < pair.matches.size(); ++k) {
      if (pair.match_active[k]) fit[set.offsets[q] + k] = (rank++ % stride) == 0;
    }
    const Eigen::Matrix3d rotation = graph->images[pair.image_idx2].rotation * graph->images[pair.image_idx1].rotation.transpose();
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rq(&R[9 * q]);
    Rq = rotation;
  }
  std::vector<int> support;
  reducer.EstimateTranslations(R, fit, options.num_irls_iterations, min_sin, 1e-4, options.max_epipolar_error,
                               &active, &t, &support);
  for (int q = 0; q < num_pairs; ++q) {
    ImagePair& pair = graph->pairs[pairs[q]];
    std::copy(active.begin() + set.offsets[q], active.begin() + set.offsets[q + 1], pair.match_active.begin());
    pair.translation = Eigen::Map<const Eigen::Vector3d>(&t[3 * q]);
    pair.valid_translation = support[q] >= options.min_num_inliers;
  }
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
  // Pairs between registered images with enough active (track) matches.
  std::vector<int> pairs;
  std::vector<size_t> scores;
  for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
    ImagePair& pair = graph->pairs[p];
    pair.valid_translation = false;
    if (!graph->images[pair.image_idx1].registered || !graph->images[pair.image_idx2].registered) continue;
    const auto num_active = std::count(pair.match_active.begin(), pair.match_active.end(), 1);
    if (num_active >= options.min_num_inliers) {
      pairs.push_back(p);
      scores.push_back(static_cast<size_t>(num_active));
    }
  }
  const std::vector<int> strongest = SelectStrongestPairsPerImage(*graph, pairs, scores, options.max_num_pairs_per_image);
  EstimatePairTranslations(options, bearings, strongest, graph);
  if (strongest.size() < pairs.size()) {
    // Images left with few valid pairs among their strongest (e.g. short
    // baselines to many neighbours of a video) get their other pairs too.
    std::vector<int> num_valid(n, 0);
    std::vector<char> estimated(graph->pairs.size(), 0);
    for (int p : strongest) {
      estimated[p] = 1;
      if (!graph->pairs[p].valid_translation) continue;
      ++num_valid[graph->pairs[p].image_idx1];
      ++num_valid[graph->pairs[p].image_idx2];
    }
    std::vector<int> rest;
    for (int p : pairs) {
      const ImagePair& pair = graph->pairs[p];
      if (!estimated[p] && (num_valid[pair.image_idx1] < options.min_num_valid_pairs_per_image ||
                            num_valid[pair.image_idx2] < options.min_num_valid_pairs_per_image)) {
        rest.push_back(p);
      }
    }
    EstimatePairTranslations(options, bearings, rest, graph);
    s.num_fallback_pairs = static_cast<int>(rest.size());
  }
  // Degree pruning, then the largest connected component.
  for (const ImagePair& pair : graph->pairs) s.num_supported_pairs += pair.valid_translation ? 1 : 0;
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
