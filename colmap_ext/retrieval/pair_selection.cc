#include "colmap_ext/retrieval/pair_selection.h"

#include <algorithm>
#include <map>

#include "colmap_ext/retrieval/view_graph.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {

std::vector<SelectedPair> SelectImagePairs(const FisherVectors& vectors,
                                           const std::vector<int>& sequential_order,
                                           const PairSelectionOptions& options,
                                           PairSelectionStats* stats, double* knn_seconds) {
  THROW_CHECK(stats != nullptr);
  THROW_CHECK_GE(options.sequential_overlap, 0);
  THROW_CHECK_GE(options.extra_edges_per_image, 0);
  const int n = static_cast<int>(vectors.rows());
  *stats = PairSelectionStats();
  stats->num_images = n;
  std::map<std::pair<int, int>, SelectedPair> pairs;
  auto add = [&](int a, int b, float similarity, uint8_t source) {
    const std::pair<int, int> key(std::min(a, b), std::max(a, b));
    auto [it, inserted] = pairs.emplace(key, SelectedPair{key.first, key.second, similarity, 0});
    it->second.sources |= source;
    return inserted;
  };

  // One search serves both: the first k neighbours of each image are its k-NN
  // pairs, the deeper ones only candidates for the extra edges.
  Timer knn_timer;
  KnnSearchOptions search = options.knn;
  search.num_neighbors += options.extra_edges_per_image;
  const KnnSearchResult knn = FindNearestNeighbors(vectors, search);
  if (knn_seconds) *knn_seconds = knn_timer.ElapsedSeconds();
  stats->exact_search = knn.exact;
  std::vector<std::vector<Neighbor>> nearest = knn.neighbors;
  for (auto& list : nearest) list.resize(std::min<size_t>(list.size(), options.knn.num_neighbors));
  const std::vector<SimilarityEdge> knn_edges = SymmetrizeNeighbors(nearest);
  for (const auto& e : knn_edges) add(e.image1, e.image2, e.similarity, kPairFromKnn);
  stats->num_knn_pairs = static_cast<int64_t>(knn_edges.size());

  std::vector<int> labels;
  stats->components_before = ConnectedComponents(n, knn_edges, &labels);
  const std::vector<SimilarityEdge> bridges = BridgeComponents(vectors, knn_edges);
  if (!bridges.empty()) {
    LOG(WARNING) << "The k-NN graph has " << stats->components_before
                 << " connected components; bridging them with " << bridges.size()
                 << " most-similar cross-component pairs. If the images really show unrelated "
                    "scenes, the mapper will split them into several models.";
  }
  std::vector<SimilarityEdge> candidates = knn_edges;
  candidates.insert(candidates.end(), bridges.begin(), bridges.end());
  const std::vector<SimilarityEdge> tree = MaximumSpanningForest(n, candidates);
  stats->num_tree_edges = static_cast<int64_t>(tree.size());
  for (const auto& e : bridges) add(e.image1, e.image2, e.similarity, kPairFromBridge);
  for (const auto& e : tree) add(e.image1, e.image2, e.similarity, kPairFromSpanningTree);
  for (const auto& e : tree) {
    if (!(pairs.at({e.image1, e.image2}).sources & kPairFromKnn)) ++stats->num_tree_only_pairs;
  }

  if (options.extra_edges_per_image > 0) {
    std::vector<SimilarityEdge> selected;
    selected.reserve(pairs.size());
    for (const auto& [key, pair] : pairs) selected.push_back({pair.image1, pair.image2, pair.similarity});
    const std::vector<SimilarityEdge> extra = StrongestExtraEdgesPerImage(
        n, SymmetrizeNeighbors(knn.neighbors), selected, options.extra_edges_per_image);
    for (const auto& e : extra) add(e.image1, e.image2, e.similarity, kPairFromExtraEdge);
    stats->num_extra_pairs = static_cast<int64_t>(extra.size());
  }

  if (options.sequential_overlap > 0) {
    THROW_CHECK_EQ(static_cast<int>(sequential_order.size()), n);
    for (int p = 0; p < n; ++p) {
      for (int q = p + 1; q < n && q <= p + options.sequential_overlap; ++q) {
        const int a = sequential_order[p];
        const int b = sequential_order[q];
        THROW_CHECK_NE(a, b);
        const float sim = vectors.row(a).dot(vectors.row(b));
        if (add(a, b, sim, kPairFromSequential)) ++stats->num_sequential_only_pairs;
      }
    }
  }

  std::vector<SelectedPair> result;
  result.reserve(pairs.size());
  std::vector<SimilarityEdge> selected_edges;
  for (const auto& [key, pair] : pairs) {
    result.push_back(pair);
    selected_edges.push_back({pair.image1, pair.image2, pair.similarity});
  }
  stats->num_pairs = static_cast<int64_t>(result.size());
  stats->components_after = ConnectedComponents(n, selected_edges, &labels);
  return result;
}

}  // namespace salientgs
