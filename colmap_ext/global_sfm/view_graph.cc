#include "colmap_ext/global_sfm/view_graph.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <map>

#include <Eigen/SparseCholesky>

#include "colmap_ext/global_sfm/graph_utils.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

Eigen::Vector2d CameraGroup::Undistort(const Eigen::Vector2d& xy) const {
  if (alpha == 0) return xy;
  const Eigen::Vector2d c(cx, cy);
  const Eigen::Vector2d p = (xy - c) * norm_scale;
  return p / (1.0 + alpha * p.squaredNorm()) / norm_scale + c;
}

Eigen::Vector3d CameraGroup::Bearing(const Eigen::Vector2d& undistorted_xy) const {
  return Eigen::Vector3d((undistorted_xy(0) - cx) / focal_length, (undistorted_xy(1) - cy) / focal_length, 1.0)
      .normalized();
}

int ViewGraph::NumRegistered() const {
  int n = 0;
  for (const auto& image : images) n += image.registered ? 1 : 0;
  return n;
}

void ViewGraph::UndistortKeypoints() {
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < static_cast<int>(images.size()); ++i) {
    SfmImage& image = images[i];
    const CameraGroup& group = groups[image.group];
    image.undistorted.resize(image.keypoints.size());
    for (size_t k = 0; k < image.keypoints.size(); ++k) image.undistorted[k] = group.Undistort(image.keypoints[k]);
  }
}

std::vector<int> SelectStrongestPairsPerImage(const ViewGraph& graph, const std::vector<int>& pairs,
                                              const std::vector<size_t>& scores, int k) {
  if (k <= 0) return pairs;
  std::vector<std::vector<std::pair<size_t, int>>> by_image(graph.images.size());
  for (size_t q = 0; q < pairs.size(); ++q) {
    const ImagePair& pair = graph.pairs[pairs[q]];
    by_image[pair.image_idx1].emplace_back(scores[q], pairs[q]);
    by_image[pair.image_idx2].emplace_back(scores[q], pairs[q]);
  }
  std::vector<char> keep(graph.pairs.size(), 0);
  for (auto& list : by_image) {
    std::sort(list.begin(), list.end(), std::greater<>());
    for (size_t q = 0; q < list.size() && q < static_cast<size_t>(k); ++q) keep[list[q].second] = 1;
  }
  std::vector<int> kept;
  for (int p : pairs) {
    if (keep[p]) kept.push_back(p);
  }
  return kept;
}

std::vector<std::vector<int>> ImageComponents(const ViewGraph& graph, const std::vector<int>& pairs) {
  const int n = static_cast<int>(graph.images.size());
  UnionFind uf(n);
  for (int p : pairs) {
    const ImagePair& pair = graph.pairs[p];
    if (graph.images[pair.image_idx1].registered && graph.images[pair.image_idx2].registered) {
      uf.Union(pair.image_idx1, pair.image_idx2);
    }
  }
  std::map<size_t, int> component_of_root;  // filled in image order: components start ordered by lowest index
  std::vector<std::vector<int>> components;
  for (int i = 0; i < n; ++i) {
    if (!graph.images[i].registered) continue;
    const auto [it, inserted] = component_of_root.emplace(uf.Find(i), static_cast<int>(components.size()));
    if (inserted) components.emplace_back();
    components[it->second].push_back(i);
  }
  std::stable_sort(components.begin(), components.end(),
                   [](const std::vector<int>& a, const std::vector<int>& b) { return a.size() > b.size(); });
  return components;
}

std::vector<ViewGraph> SplitViewGraph(ViewGraph&& graph, const std::vector<std::vector<int>>& components) {
  const int n = static_cast<int>(graph.images.size());
  std::vector<int> component_of(n, -1), new_idx(n, -1);
  for (size_t k = 0; k < components.size(); ++k) {
    for (size_t j = 0; j < components[k].size(); ++j) {
      const int i = components[k][j];
      THROW_CHECK_MSG(i >= 0 && i < n && component_of[i] < 0,
                      "SplitViewGraph: image " << i << " is out of range or in two sets");
      THROW_CHECK_MSG(j == 0 || i > components[k][j - 1], "SplitViewGraph: image indices must ascend");
      component_of[i] = static_cast<int>(k);
      new_idx[i] = static_cast<int>(j);
    }
  }
  std::vector<ViewGraph> subgraphs(components.size());
  for (size_t k = 0; k < components.size(); ++k) {
    ViewGraph& sub = subgraphs[k];
    sub.groups = graph.groups;
    for (CameraGroup& group : sub.groups) {
      std::vector<int> idxs;
      for (int i : group.image_idxs) {
        if (component_of[i] == static_cast<int>(k)) idxs.push_back(new_idx[i]);
      }
      group.image_idxs = std::move(idxs);
    }
    for (int i : components[k]) sub.images.push_back(std::move(graph.images[i]));
  }
  for (ImagePair& pair : graph.pairs) {
    const int k = component_of[pair.image_idx1];
    if (k < 0 || k != component_of[pair.image_idx2]) continue;
    pair.image_idx1 = new_idx[pair.image_idx1];
    pair.image_idx2 = new_idx[pair.image_idx2];
    subgraphs[k].pairs.push_back(std::move(pair));
  }
  graph = ViewGraph();
  return subgraphs;
}

double CholeskyCoupling(int num_images, const std::vector<std::pair<int, int>>& edges) {
  if (num_images <= 0) return 0;
  // Any SPD matrix of the pattern will do: the graph Laplacian plus the identity.
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> diagonal(num_images, 1.0);
  for (const auto& [a, b] : edges) {
    if (a == b) continue;
    entries.emplace_back(std::max(a, b), std::min(a, b), -1.0);
    diagonal[a] += 1;
    diagonal[b] += 1;
  }
  for (int i = 0; i < num_images; ++i) entries.emplace_back(i, i, diagonal[i]);
  Eigen::SparseMatrix<double> A(num_images, num_images);
  A.setFromTriplets(entries.begin(), entries.end());  // duplicates add up: still SPD
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> llt(A);
  if (llt.info() != Eigen::Success) return num_images;
  const Eigen::SparseMatrix<double>& L = llt.matrixL().nestedExpression();
  double sum_squares = 0;
  for (int j = 0; j < L.outerSize(); ++j) {
    const double count = L.outerIndexPtr()[j + 1] - L.outerIndexPtr()[j];
    sum_squares += count * count;
  }
  return std::sqrt(sum_squares / num_images);
}

}  // namespace salientgs
