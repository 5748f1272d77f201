#include "colmap_ext/global_sfm/view_graph.h"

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

}  // namespace salientgs
