#include "tests/integration/pose_alignment.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace testing {

PoseComparison ComparePosesAfterSim3(const Reconstruction& estimate, const Reconstruction& ground_truth) {
  std::vector<const Image*> est_images, gt_images;
  for (const image_t id : ground_truth.ImageIds()) {
    const Image* est = estimate.FindImageWithName(ground_truth.GetImage(id).name);
    if (est == nullptr) continue;
    est_images.push_back(est);
    gt_images.push_back(&ground_truth.GetImage(id));
  }
  THROW_CHECK_GE(est_images.size(), 3u);
  Eigen::Matrix3Xd gt_centers(3, gt_images.size()), est_centers(3, est_images.size());
  for (size_t k = 0; k < gt_images.size(); ++k) {
    gt_centers.col(k) = gt_images[k]->ProjectionCenter();
    est_centers.col(k) = est_images[k]->ProjectionCenter();
  }
  // est = s R gt + t.
  const Eigen::Matrix4d T = Eigen::umeyama(gt_centers, est_centers, /*with_scaling=*/true);
  const double scale = std::cbrt(T.topLeftCorner<3, 3>().determinant());
  THROW_CHECK_GT(scale, 0);
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>() / scale;
  PoseComparison result;
  result.num_images = gt_images.size();
  std::vector<double> rotation_errors;
  for (size_t k = 0; k < gt_images.size(); ++k) {
    // x_cam = R_est (s R X + t) + t_est, so R_est R must equal R_gt.
    const Eigen::Matrix3d delta = est_images[k]->cam_from_world.rotation.toRotationMatrix() * R *
                                  gt_images[k]->cam_from_world.rotation.toRotationMatrix().transpose();
    rotation_errors.push_back(Eigen::AngleAxisd(delta).angle() * 180 / M_PI);
    const Eigen::Vector3d aligned = (R.transpose() * (est_centers.col(k) - T.topRightCorner<3, 1>())) / scale;
    result.max_center_error = std::max(result.max_center_error, (aligned - gt_centers.col(k)).norm());
  }
  result.max_rotation_error_deg = *std::max_element(rotation_errors.begin(), rotation_errors.end());
  std::nth_element(rotation_errors.begin(), rotation_errors.begin() + rotation_errors.size() / 2,
                   rotation_errors.end());
  result.median_rotation_error_deg = rotation_errors[rotation_errors.size() / 2];
  return result;
}

}  // namespace testing
}  // namespace salientgs
