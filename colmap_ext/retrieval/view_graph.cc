#include "colmap_ext/retrieval/view_graph.h"

#include <algorithm>
#include <map>
#include <set>
#include <utility>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/connected_components.hpp>
#include <boost/graph/kruskal_min_spanning_tree.hpp>

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                                    boost::property<boost::edge_weight_t, double>>;

Graph MakeGraph(int num_images, const std::vector<SimilarityEdge>& edges, bool negate) {
  Graph graph(num_images);
  for (const auto& e : edges) {
    THROW_CHECK_LT(e.image1, num_images);
    THROW_CHECK_LT(e.image2, num_images);
    boost::add_edge(e.image1, e.image2, negate ? -double(e.similarity) : double(e.similarity), graph);
  }
  return graph;
}

bool EdgeOrder(const SimilarityEdge& a, const SimilarityEdge& b) {
  return std::make_pair(a.image1, a.image2) < std::make_pair(b.image1, b.image2);
}

}  // namespace

std::vector<SimilarityEdge> SymmetrizeNeighbors(const std::vector<std::vector<Neighbor>>& neighbors) {
  std::map<std::pair<int, int>, float> unique;
  for (int i = 0; i < static_cast<int>(neighbors.size()); ++i) {
    for (const Neighbor& nb : neighbors[i]) {
      THROW_CHECK_NE(nb.index, i);
      const std::pair<int, int> key(std::min(i, nb.index), std::max(i, nb.index));
      auto [it, inserted] = unique.emplace(key, nb.similarity);
      if (!inserted) it->second = std::max(it->second, nb.similarity);
    }
  }
  std::vector<SimilarityEdge> edges;
  edges.reserve(unique.size());
  for (const auto& [key, sim] : unique) edges.push_back({key.first, key.second, sim});
  return edges;
}

int ConnectedComponents(int num_images, const std::vector<SimilarityEdge>& edges,
                        std::vector<int>* labels) {
  const Graph graph = MakeGraph(num_images, edges, false);
  std::vector<int> raw(num_images, 0);
  const int count = num_images == 0 ? 0 : static_cast<int>(boost::connected_components(graph, raw.data()));
  // Renumber by first appearance so labels do not depend on Boost's traversal.
  std::vector<int> remap(count, -1);
  int next = 0;
  labels->assign(num_images, 0);
  for (int i = 0; i < num_images; ++i) {
    if (remap[raw[i]] < 0) remap[raw[i]] = next++;
    (*labels)[i] = remap[raw[i]];
  }
  return count;
}

std::vector<SimilarityEdge> MaximumSpanningForest(int num_images,
                                                  const std::vector<SimilarityEdge>& edges) {
  // Minimum spanning tree of the negated similarities = maximum spanning tree.
  // Deterministic: the same edge list always gives the same tree.
  const Graph graph = MakeGraph(num_images, edges, true);
  std::vector<boost::graph_traits<Graph>::edge_descriptor> tree;
  boost::kruskal_minimum_spanning_tree(graph, std::back_inserter(tree));
  std::vector<SimilarityEdge> result;
  result.reserve(tree.size());
  const auto weights = boost::get(boost::edge_weight, graph);
  for (const auto& e : tree) {
    const int a = static_cast<int>(boost::source(e, graph));
    const int b = static_cast<int>(boost::target(e, graph));
    result.push_back({std::min(a, b), std::max(a, b), static_cast<float>(-weights[e])});
  }
  std::sort(result.begin(), result.end(), EdgeOrder);
  return result;
}

std::vector<SimilarityEdge> BridgeComponents(const FisherVectors& vectors,
                                             const std::vector<SimilarityEdge>& edges) {
  const int n = static_cast<int>(vectors.rows());
  std::vector<SimilarityEdge> all = edges;
  std::vector<SimilarityEdge> bridges;
  std::vector<int> labels;
  for (int num = ConnectedComponents(n, all, &labels); num > 1; num = ConnectedComponents(n, all, &labels)) {
    std::vector<int> sizes(num, 0);
    for (int l : labels) ++sizes[l];
    const int largest = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
    // Best outside pair per component, from blocks of exact inner products.
    std::vector<SimilarityEdge> best(num, SimilarityEdge{-1, -1, -2.f});
    std::vector<int> rows;
    for (int i = 0; i < n; ++i) {
      if (labels[i] != largest) rows.push_back(i);
    }
    const int block = 256;
    for (size_t start = 0; start < rows.size(); start += block) {
      const int count = static_cast<int>(std::min<size_t>(block, rows.size() - start));
      FisherVectors queries(count, vectors.cols());
      for (int r = 0; r < count; ++r) queries.row(r) = vectors.row(rows[start + r]);
      const Eigen::MatrixXf sims = queries * vectors.transpose();
      for (int r = 0; r < count; ++r) {
        const int i = rows[start + r];
        SimilarityEdge& b = best[labels[i]];
        for (int j = 0; j < n; ++j) {
          if (labels[j] == labels[i]) continue;
          const float s = sims(r, j);
          // Ties: the smaller (i, j) wins, independent of the block layout.
          const std::pair<int, int> key(std::min(i, j), std::max(i, j));
          if (s > b.similarity ||
              (s == b.similarity && key < std::make_pair(b.image1, b.image2))) {
            b = {key.first, key.second, s};
          }
        }
      }
    }
    for (int c = 0; c < num; ++c) {
      if (c == largest) continue;
      THROW_CHECK_GE(best[c].image1, 0);
      const bool duplicate = std::any_of(bridges.begin(), bridges.end(), [&](const SimilarityEdge& e) {
        return e.image1 == best[c].image1 && e.image2 == best[c].image2;
      });
      if (duplicate) continue;
      bridges.push_back(best[c]);
      all.push_back(best[c]);
    }
  }
  std::sort(bridges.begin(), bridges.end(), EdgeOrder);
  return bridges;
}

std::vector<SimilarityEdge> StrongestExtraEdgesPerImage(int num_images,
                                                        const std::vector<SimilarityEdge>& candidates,
                                                        const std::vector<SimilarityEdge>& selected,
                                                        int edges_per_image) {
  THROW_CHECK_GE(edges_per_image, 0);
  std::vector<SimilarityEdge> added;
  if (edges_per_image == 0) return added;
  // Each image's candidates, most similar first.
  std::vector<std::vector<Neighbor>> ranked(num_images);
  for (const auto& e : candidates) {
    THROW_CHECK_LT(e.image1, num_images);
    THROW_CHECK_LT(e.image2, num_images);
    THROW_CHECK_NE(e.image1, e.image2);
    ranked[e.image1].push_back({e.image2, e.similarity});
    ranked[e.image2].push_back({e.image1, e.similarity});
  }
  std::set<std::pair<int, int>> taken;
  for (const auto& e : selected) taken.emplace(std::min(e.image1, e.image2), std::max(e.image1, e.image2));
  for (int i = 0; i < num_images; ++i) {
    std::sort(ranked[i].begin(), ranked[i].end(), [](const Neighbor& a, const Neighbor& b) {
      return a.similarity != b.similarity ? a.similarity > b.similarity : a.index < b.index;
    });
    int count = 0;
    for (const Neighbor& nb : ranked[i]) {
      if (count == edges_per_image) break;
      const std::pair<int, int> key(std::min(i, nb.index), std::max(i, nb.index));
      if (!taken.insert(key).second) continue;
      added.push_back({key.first, key.second, nb.similarity});
      ++count;
    }
  }
  std::sort(added.begin(), added.end(), EdgeOrder);
  return added;
}

}  // namespace salientgs
