#include "colmap_ext/global_sfm/pose_evaluation.h"

#include <gtest/gtest.h>

namespace salientgs {
namespace {

TEST(PoseEvaluation, AucOfKnownErrors) {
  EXPECT_NEAR(PoseAuc({0, 0, 0, 0}, 1.0), 1.0, 1e-12);
  EXPECT_NEAR(PoseAuc({2, 3}, 1.0), 0.0, 1e-12);
  // Half the pairs exact, half failed: recall 0.5 everywhere.
  EXPECT_NEAR(PoseAuc({0, 1e9}, 5.0), 0.5, 1e-12);
  // One error at 0.5 of the threshold: recall 1 on the second half.
  EXPECT_NEAR(PoseAuc({0.5}, 1.0), 0.5, 1e-12);
}

Reconstruction MakeModel(const std::vector<Rigid3d>& poses) {
  Reconstruction model;
  model.AddCamera(Camera::Create(1, CameraModelId::kSimplePinhole, 500, 640, 480));
  for (size_t k = 0; k < poses.size(); ++k) {
    Image image;
    image.image_id = static_cast<image_t>(k + 1);
    image.name = "img" + std::to_string(k) + ".jpg";
    image.camera_id = 1;
    image.cam_from_world = poses[k];
    model.AddImage(image);
  }
  return model;
}

TEST(PoseEvaluation, SimilarityTransformedModelIsExact) {
  std::vector<Rigid3d> gt, est;
  const Eigen::Quaterniond world_rotation(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const double scale = 3.5;
  const Eigen::Vector3d shift(1, -2, 0.5);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitY()));
    const Eigen::Vector3d center(std::cos(k), std::sin(k), 0.1 * k);
    gt.emplace_back(q, -(q * center));
    // est world = gt world transformed: X_est = scale * W X_gt + shift.
    const Eigen::Quaterniond q_est = q * world_rotation.conjugate();
    const Eigen::Vector3d c_est = scale * (world_rotation * center) + shift;
    est.emplace_back(q_est, -(q_est * c_est));
  }
  const PoseEvaluation ev = EvaluatePoses(MakeModel(est), MakeModel(gt));
  EXPECT_EQ(ev.num_registered, 8);
  EXPECT_LT(ev.median_rotation_error, 1e-6);
  EXPECT_LT(ev.median_relative_center_error, 1e-9);
  EXPECT_NEAR(ev.auc1, 100.0, 1e-6);
}

TEST(PoseEvaluation, MissingImagesFailTheirPairs) {
  std::vector<Rigid3d> gt;
  for (int k = 0; k < 4; ++k) gt.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(k, 0.5 * k * k, 1));
  std::vector<Rigid3d> est(gt.begin(), gt.begin() + 3);
  const PoseEvaluation ev = EvaluatePoses(MakeModel(est), MakeModel(gt));
  EXPECT_EQ(ev.num_registered, 3);
  EXPECT_NEAR(ev.auc5, 50.0, 1e-6);  // 3 of 6 pairs exist and are exact
}

}  // namespace
}  // namespace salientgs
