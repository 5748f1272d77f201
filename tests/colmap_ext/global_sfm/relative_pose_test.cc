// Relative poses (stage 3) of hand-made pairs with a known pose: a general scene through its
// fundamental matrix, and a planar scene whose verified "fundamental matrix" is one of the many
// that a plane leaves undetermined, as two-view verification reports for such pairs when its
// RANSAC happens to prefer F over H.
#include "colmap_ext/global_sfm/relative_pose.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "colmap_ext/global_sfm/geometry.h"

namespace salientgs {
namespace {

double RotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::max(-1.0, std::min(1.0, ((a.transpose() * b).trace() - 1.0) / 2.0));
  return std::acos(c) * 180.0 / M_PI;
}

// Two views of one camera group: x_cam2 = rotation * x_cam1 + translation. Points of the first
// camera's frame are projected into both with 0.2 px of noise.
struct TwoViews {
  Eigen::Matrix3d K;
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  ViewGraph graph;
};

TwoViews MakeTwoViews(const std::vector<Eigen::Vector3d>& points_cam1, uint32_t seed) {
  TwoViews t;
  t.K << 300, 0, 160, 0, 300, 120, 0, 0, 1;
  t.rotation = RotationExp(Eigen::Vector3d(0.02, 0.17, -0.03));
  t.translation = Eigen::Vector3d(-1.0, 0.1, 0.05);
  CameraGroup group;
  group.focal_length = 300;
  group.cx = 160;
  group.cy = 120;
  t.graph.groups.push_back(group);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.2);
  t.graph.images.resize(2);
  ImagePair pair;
  pair.image_idx1 = 0;
  pair.image_idx2 = 1;
  for (size_t k = 0; k < points_cam1.size(); ++k) {
    const Eigen::Vector3d x1 = t.K * points_cam1[k];
    const Eigen::Vector3d x2 = t.K * (t.rotation * points_cam1[k] + t.translation);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d& x = i == 0 ? x1 : x2;
      const Eigen::Vector2d pixel = x.hnormalized() + Eigen::Vector2d(noise(rng), noise(rng));
      t.graph.images[i].group = 0;
      t.graph.images[i].keypoints.push_back(pixel);
      t.graph.images[i].undistorted.push_back(pixel);
    }
    pair.matches.emplace_back(static_cast<int>(k), static_cast<int>(k));
  }
  t.graph.pairs.push_back(pair);
  return t;
}

TEST(RelativePose, GeneralSceneFromItsFundamentalMatrix) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> xy(-0.4, 0.4), depth(3.0, 8.0);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 80; ++k) {
    const double z = depth(rng);
    points.emplace_back(xy(rng) * z, xy(rng) * z, z);
  }
  TwoViews t = MakeTwoViews(points, 4);
  ImagePair& pair = t.graph.pairs[0];
  pair.matrix = t.K.inverse().transpose() * Skew(t.translation) * t.rotation * t.K.inverse();
  const RelativePoseOptions options;
  EstimateRelativePoses(options, ComputeBearings(t.graph), &t.graph);
  EXPECT_TRUE(pair.valid_rotation);
  EXPECT_GE(pair.num_inliers, 70);
  EXPECT_LT(RotationErrorDeg(pair.rotation, t.rotation), 0.2);
  EXPECT_GT(pair.translation.normalized().dot(t.translation.normalized()), 0.99);
}

TEST(RelativePose, PlanarSceneLabelledEpipolarStillGivesItsRotation) {
  // 60 points of the plane z = 5 in the first camera's frame.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(-2.0, 2.0), y(-1.5, 1.5);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 60; ++k) points.emplace_back(x(rng), y(rng), 5.0);
  TwoViews t = MakeTwoViews(points, 6);
  ImagePair& pair = t.graph.pairs[0];
  // x2 ~ H x1 for the plane n^T X = d (n = z, d = 5); every F = [e']_x H satisfies x2^T F x1 = 0
  // on all matches, whatever the epipole e'. Verification returns one of them: here one whose
  // epipole is far from the true one, so its essential matrix decomposes to a wrong pose.
  const Eigen::Matrix3d H =
      t.K * (t.rotation + t.translation * Eigen::Vector3d(0, 0, 1).transpose() / 5.0) * t.K.inverse();
  pair.type = PairType::kEpipolar;
  pair.matrix = Skew(Eigen::Vector3d(900.0, -700.0, 1.0)) * H;
  const RelativePoseOptions options;
  EstimateRelativePoses(options, ComputeBearings(t.graph), &t.graph);
  EXPECT_TRUE(pair.valid_rotation) << pair.num_inliers << " supporters";
  EXPECT_GE(pair.num_inliers, 50);
  EXPECT_LT(RotationErrorDeg(pair.rotation, t.rotation), 0.5);
  ASSERT_EQ(pair.match_errors.size(), pair.matches.size());
}

}  // namespace
}  // namespace salientgs
