#include "colmap_ext/global_sfm/view_graph.h"

#include <algorithm>
#include <functional>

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

}  // namespace salientgs
