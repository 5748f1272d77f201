#include "colmap_ext/global_sfm/geometry.h"

#include <random>

#include <gtest/gtest.h>

namespace salientgs {
namespace {

Eigen::Matrix3d RandomRotation(std::mt19937* rng, double max_angle) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, max_angle);
  return RotationExp(Eigen::Vector3d(n(*rng), n(*rng), n(*rng)).normalized() * u(*rng));
}

TEST(Geometry, RotationLogExpRoundTrip) {
  std::mt19937 rng(1);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Matrix3d R = RandomRotation(&rng, 3.0);
    EXPECT_LT((RotationExp(RotationLog(R)) - R).norm(), 1e-12);
    EXPECT_NEAR(RotationAngle(R), RotationLog(R).norm(), 1e-12);
  }
  EXPECT_NEAR(RotationAngle(RotationExp(Eigen::Vector3d(1e-9, 0, 0))), 1e-9, 1e-15);
}

TEST(Geometry, EssentialDecompositionContainsTruePose) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d R = RandomRotation(&rng, 0.5);
    const Eigen::Vector3d t = Eigen::Vector3d::Random().normalized();
    const auto candidates = DecomposeEssentialMatrix(Skew(t) * R);
    double best = 1e9;
    for (const auto& c : candidates) {
      best = std::min(best, RotationAngle(c.rotation * R.transpose()) + (c.translation - t).norm());
    }
    EXPECT_LT(best, 1e-9);
  }
}

TEST(Geometry, HomographyDecompositionContainsTruePose) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d R = RandomRotation(&rng, 0.3);
    const Eigen::Vector3d t = Eigen::Vector3d::Random().normalized() * 0.5;
    const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1).normalized();  // plane n.X = d in camera 1
    const double d = 4.0;
    const Eigen::Matrix3d H = 2.5 * (R + t * n.transpose() / d);
    const auto candidates = DecomposeHomographyMatrix(H);
    ASSERT_FALSE(candidates.empty());
    double best = 1e9;
    for (const auto& c : candidates) {
      best = std::min(best, RotationAngle(c.rotation * R.transpose()) + (c.translation - t.normalized()).norm());
    }
    EXPECT_LT(best, 1e-6);
  }
  // Pure rotation: one candidate, t = 0.
  const Eigen::Matrix3d R = RandomRotation(&rng, 0.3);
  const auto rotation_only = DecomposeHomographyMatrix(3.0 * R);
  ASSERT_EQ(rotation_only.size(), 1u);
  EXPECT_LT(RotationAngle(rotation_only[0].rotation * R.transpose()), 1e-9);
  EXPECT_EQ(rotation_only[0].translation.norm(), 0.0);
}

TEST(Geometry, CheiralityAgreesWithTriangulatedDepths) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  int agree = 0, total = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Matrix3d R = RandomRotation(&rng, 0.4);
    const Eigen::Vector3d t = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3d X(u(rng), u(rng), 3 + u(rng));  // in camera 1
    const Eigen::Vector3d X2 = R * X + t;
    const double sign = (u(rng) > 0) ? 1.0 : -1.0;  // sometimes flip one ray
    const Eigen::Vector3d x1 = X.normalized();
    const Eigen::Vector3d x2 = sign * X2.normalized();
    const bool in_front = X2(2) > 0 && sign > 0;
    agree += RaysCheiral(R * x1, x2, t) == in_front;
    ++total;
  }
  EXPECT_EQ(agree, total);
}

TEST(Geometry, FundamentalIrlsRecoversExactF) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Matrix3d R = RandomRotation(&rng, 0.3);
  const Eigen::Vector3d t(1, 0.2, 0.1);
  Eigen::Matrix3d K;
  K << 900, 0, 500, 0, 900, 375, 0, 0, 1;
  const Eigen::Matrix3d F = K.inverse().transpose() * Skew(t) * R * K.inverse();
  std::vector<Eigen::Vector2d> p1, p2;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d X(2 * u(rng), 2 * u(rng), 5 + u(rng));
    p1.push_back((K * X).hnormalized());
    p2.push_back((K * (R * X + t)).hnormalized());
  }
  const Eigen::Matrix3d Fe = FitFundamentalMatrixIrls(p1, p2, Eigen::Matrix3d::Zero(), 5);
  const Eigen::Matrix3d Fn = F / F.norm();
  EXPECT_LT(std::min((Fe - Fn).norm(), (Fe + Fn).norm()), 1e-6);
}

}  // namespace
}  // namespace salientgs
