// The closed-form Jacobian of the bundle adjustment residual equals AutoDiff of
// the templated functor, for every written camera model, with the principal
// point free or fixed, at general and near-zero rotations.
#include "colmap_ext/global_sfm/reprojection_cost.h"

#include <random>

#include <gtest/gtest.h>

namespace salientgs {
namespace {

template <int kNumParams>
void ExpectAnalyticMatchesAutoDiff(double rotation_scale, bool fixed_pp, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector2d observed(500 + 300 * u(*rng), 380 + 200 * u(*rng));
  double pose[kPoseBlockSize], xyz[3], camera[kCameraBlockSize] = {0};
  for (int k = 0; k < 3; ++k) pose[k] = rotation_scale * u(*rng);
  for (int k = 3; k < 6; ++k) pose[k] = u(*rng);
  // A world point 1..3 units in front of the camera.
  double in_cam[3] = {0.6 * u(*rng), 0.6 * u(*rng), 2 + u(*rng)}, minus_t[3], inverse[3] = {-pose[0], -pose[1], -pose[2]};
  for (int k = 0; k < 3; ++k) minus_t[k] = in_cam[k] - pose[3 + k];
  ceres::AngleAxisRotatePoint(inverse, minus_t, xyz);
  camera[0] = 800 + 100 * u(*rng);
  camera[1] = 500 + 10 * u(*rng);
  camera[2] = 380 + 10 * u(*rng);
  if (kNumParams >= 4) camera[3] = 0.1 * u(*rng);
  if (kNumParams >= 5) camera[4] = 0.05 * u(*rng);
  // The analytic cost reads a fixed principal point from the camera block.
  const bool fixed = fixed_pp;
  AnalyticReprojectionCost<kNumParams> analytic(observed, &fixed);
  ceres::AutoDiffCostFunction<ReprojectionFunctor<kNumParams>, 2, kPoseBlockSize, 3, kCameraBlockSize> autodiff(
      new ReprojectionFunctor<kNumParams>(observed, fixed_pp ? camera + 1 : nullptr));

  const double* params[3] = {pose, xyz, camera};
  double r_a[2], r_d[2];
  double J_a[3][2 * kCameraBlockSize], J_d[3][2 * kCameraBlockSize];
  double* jac_a[3] = {J_a[0], J_a[1], J_a[2]};
  double* jac_d[3] = {J_d[0], J_d[1], J_d[2]};
  ASSERT_TRUE(analytic.Evaluate(params, r_a, jac_a));
  ASSERT_TRUE(autodiff.Evaluate(params, r_d, jac_d));
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(r_a[k], r_d[k], 1e-9);
  const int sizes[3] = {kPoseBlockSize, 3, kCameraBlockSize};
  for (int block = 0; block < 3; ++block) {
    for (int k = 0; k < 2 * sizes[block]; ++k) {
      EXPECT_NEAR(J_a[block][k], J_d[block][k], 1e-9 * (1 + std::abs(J_d[block][k])))
          << kNumParams << " params, block " << block << ", entry " << k << ", rotation " << rotation_scale;
    }
  }
  // Residuals alone, and a constant block (null Jacobian) leave the others as they are.
  double r_only[2];
  ASSERT_TRUE(analytic.Evaluate(params, r_only, nullptr));
  EXPECT_EQ(r_only[0], r_a[0]);
  double J_point[6];
  double* partial[3] = {nullptr, J_point, nullptr};
  ASSERT_TRUE(analytic.Evaluate(params, r_only, partial));
  for (int k = 0; k < 6; ++k) EXPECT_EQ(J_point[k], J_a[1][k]);
}

TEST(ReprojectionCost, AnalyticJacobianMatchesAutoDiff) {
  std::mt19937 rng(5);
  // (Near theta = 1e-7 AutoDiff itself loses digits to 1 - cos(theta); the
  // series branch is checked at 1e-4, the first-order one at 1e-9.)
  for (const double rotation_scale : {2.0, 0.3, 1e-2, 1e-4, 1e-9, 0.0}) {
    for (const bool fixed_pp : {false, true}) {
      for (int trial = 0; trial < 20; ++trial) {
        ExpectAnalyticMatchesAutoDiff<3>(rotation_scale, fixed_pp, &rng);
        ExpectAnalyticMatchesAutoDiff<4>(rotation_scale, fixed_pp, &rng);
        ExpectAnalyticMatchesAutoDiff<5>(rotation_scale, fixed_pp, &rng);
      }
    }
  }
}

}  // namespace
}  // namespace salientgs
