#include "colmap_ext/synthetic/synthetic_database.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "colmap_ext/io/database.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/synthetic/camera_placement.h"
#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

SyntheticDatabaseOptions SmallOptions() {
  SyntheticDatabaseOptions options;
  options.num_images = 16;
  options.num_points = 1500;
  options.keep_probability = 0.4;
  return options;
}

// Pixel distance of x2 from the epipolar line F x1 (both homogeneous pixels).
double EpipolarDistance(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  const Eigen::Vector3d line = F * x1.homogeneous();
  return std::abs(line.dot(x2.homogeneous())) / line.head<2>().norm();
}

// The keypoint with its distortion removed, in pinhole pixels of the true camera.
Eigen::Vector2d Undistort(const Camera& camera, const Eigen::Vector2d& xy) {
  const Eigen::Vector2d uv = camera.CamFromImg(xy);
  return (camera.CalibrationMatrix() * uv.homogeneous()).hnormalized();
}

TEST(CameraPlacement, LookAtPutsTargetOnTheOpticalAxisWithUpUpwards) {
  const Eigen::Vector3d center(5, 1, 2), target(0.3, -0.2, 0.1);
  const Rigid3d pose = LookAt(center, target);
  EXPECT_NEAR((pose.Center() - center).norm(), 0, 1e-12);
  const Eigen::Vector3d t_cam = pose * target;
  EXPECT_NEAR(t_cam.x(), 0, 1e-12);
  EXPECT_NEAR(t_cam.y(), 0, 1e-12);
  EXPECT_NEAR(t_cam.z(), (target - center).norm(), 1e-12);
  // A point above the target appears above the image centre (negative y).
  EXPECT_LT((pose * (target + Eigen::Vector3d(0, 0, 0.5))).y(), 0);
  EXPECT_THROW(LookAt(center, center), Error);
  EXPECT_THROW(LookAt(Eigen::Vector3d(0, 0, 5), Eigen::Vector3d::Zero()), Error);
}

TEST(CameraPlacement, FundamentalAndEssentialMatchProjections) {
  const Rigid3d pose1 = LookAt(Eigen::Vector3d(4, 0, 1), Eigen::Vector3d::Zero());
  const Rigid3d pose2 = LookAt(Eigen::Vector3d(3, 3, -0.5), Eigen::Vector3d(0.1, 0, 0));
  Eigen::Matrix3d K1, K2;
  K1 << 800, 0, 320, 0, 810, 240, 0, 0, 1;
  K2 << 600, 0, 300, 0, 600, 250, 0, 0, 1;
  const Eigen::Matrix3d F = FundamentalFromPoses(K1, pose1, K2, pose2);
  const Eigen::Matrix3d E = EssentialFromPoses(pose1, pose2);
  EXPECT_NEAR(F.norm(), 1.0, 1e-12);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d X(u(rng), u(rng), u(rng));
    const Eigen::Vector3d n1 = pose1 * X, n2 = pose2 * X;
    const Eigen::Vector2d x1 = (K1 * n1).hnormalized(), x2 = (K2 * n2).hnormalized();
    EXPECT_LT(EpipolarDistance(F, x1, x2), 1e-8);
    EXPECT_NEAR(n2.normalized().dot(E * n1.normalized()), 0, 1e-12);
  }
}

TEST(SyntheticDatabase, OptionsCheckRejectsBadValues) {
  EXPECT_TRUE(SyntheticDatabaseOptions().Check());
  SyntheticDatabaseOptions options;
  options.num_images = 1;
  EXPECT_FALSE(options.Check());
  options = SyntheticDatabaseOptions();
  options.keep_probability = 0;
  EXPECT_FALSE(options.Check());
  options = SyntheticDatabaseOptions();
  options.epipolar_outlier_fraction = 1.5;
  EXPECT_FALSE(options.Check());
  options = SyntheticDatabaseOptions();
  options.ring_radius = 1.0;  // inside the point box
  EXPECT_FALSE(options.Check());
  EXPECT_THROW(SynthesizeDatabase(options), Error);
}

TEST(SyntheticDatabase, GroundTruthExplainsKeypointsAndMatches) {
  const SyntheticDatabaseOptions options = SmallOptions();
  const SyntheticDatabase scene = SynthesizeDatabase(options);
  const Reconstruction& gt = scene.ground_truth;
  ASSERT_NO_THROW(gt.Verify());
  ASSERT_EQ(scene.images.size(), 16u);
  ASSERT_EQ(gt.NumImages(), 16u);
  EXPECT_GT(gt.NumPoints3D(), 1000u);
  EXPECT_NEAR(scene.MeanKeypointsPerImage(), 0.4 * 1500, 0.1 * 1500);
  // Every observation lies within 5 sigma of the true projection (true camera, k1 included).
  double sum_sq = 0;
  size_t n = 0;
  for (const auto& [point_id, point] : gt.Points3D()) {
    for (const TrackElement& e : point.track) {
      const Image& image = gt.GetImage(e.image_id);
      const auto xy = gt.GetCamera(image.camera_id).ProjectPoint(image.cam_from_world * point.xyz);
      ASSERT_TRUE(xy.has_value());
      const double d = (*xy - image.points2D[e.point2D_idx].xy).norm();
      EXPECT_LT(d, 5 * options.pixel_noise);
      sum_sq += d * d;
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(sum_sq / n), std::sqrt(2.0) * options.pixel_noise, 0.05);
  // With the true focal as prior-less guess: the database camera is COLMAP's default.
  EXPECT_DOUBLE_EQ(scene.cameras[0].params[0], 1200.0);
  EXPECT_FALSE(scene.cameras[0].has_prior_focal_length);
  // Every pair: valid indices, same 3D point on both sides, F holds after undistortion.
  ASSERT_FALSE(scene.pairs.empty());
  const Camera& camera = gt.GetCamera(1);
  std::vector<double> distances;
  for (const auto& pair : scene.pairs) {
    ASSERT_LT(pair.image_id1, pair.image_id2);
    EXPECT_EQ(pair.geometry.config, TwoViewGeometryConfig::kUncalibrated);
    EXPECT_TRUE(pair.geometry.E.isZero());
    EXPECT_GE(pair.geometry.inlier_matches.size(), 30u);
    const Image& im1 = gt.GetImage(pair.image_id1);
    const Image& im2 = gt.GetImage(pair.image_id2);
    for (const FeatureMatch& m : pair.geometry.inlier_matches) {
      ASSERT_LT(m.point2D_idx1, scene.keypoints[pair.image_id1 - 1].size());
      ASSERT_LT(m.point2D_idx2, scene.keypoints[pair.image_id2 - 1].size());
      EXPECT_EQ(im1.points2D[m.point2D_idx1].point3D_id, im2.points2D[m.point2D_idx2].point3D_id);
      // The noise of x1 moves the epipolar line too (more near the epipole): a loose bound per
      // match, a tight one on the median.
      const double d = EpipolarDistance(pair.geometry.F, Undistort(camera, im1.points2D[m.point2D_idx1].xy),
                                        Undistort(camera, im2.points2D[m.point2D_idx2].xy));
      EXPECT_LT(d, 20 * options.pixel_noise);
      distances.push_back(d);
    }
  }
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  EXPECT_LT(distances[distances.size() / 2], options.pixel_noise);
  EXPECT_EQ(scene.NumOutliers(), 0u);
}

TEST(SyntheticDatabase, IsDeterministicPerSeed) {
  SyntheticDatabaseOptions options = SmallOptions();
  options.epipolar_outlier_fraction = 0.05;
  const SyntheticDatabase a = SynthesizeDatabase(options);
  const SyntheticDatabase b = SynthesizeDatabase(options);
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  for (size_t p = 0; p < a.pairs.size(); ++p) {
    ASSERT_EQ(a.pairs[p].geometry.inlier_matches.size(), b.pairs[p].geometry.inlier_matches.size());
    for (size_t k = 0; k < a.pairs[p].geometry.inlier_matches.size(); ++k) {
      EXPECT_EQ(a.pairs[p].geometry.inlier_matches[k].point2D_idx2,
                b.pairs[p].geometry.inlier_matches[k].point2D_idx2);
    }
  }
  options.seed = 1;
  const SyntheticDatabase c = SynthesizeDatabase(options);
  EXPECT_NE(a.keypoints[0][0].x, c.keypoints[0][0].x);
}

TEST(SyntheticDatabase, InjectsEpipolarConsistentAndRandomOutliers) {
  SyntheticDatabaseOptions options = SmallOptions();
  options.epipolar_outlier_fraction = 0.1;
  const SyntheticDatabase epipolar = SynthesizeDatabase(options);
  const double fraction = static_cast<double>(epipolar.NumOutliers()) / epipolar.NumMatches();
  EXPECT_NEAR(fraction, 0.1, 0.02);
  const Reconstruction& gt = epipolar.ground_truth;
  const Camera& camera = gt.GetCamera(1);
  size_t checked = 0;
  for (const auto& pair : epipolar.pairs) {
    const Image& im1 = gt.GetImage(pair.image_id1);
    const Image& im2 = gt.GetImage(pair.image_id2);
    for (size_t k = 0; k < pair.is_outlier.size(); ++k) {
      if (!pair.is_outlier[k]) continue;
      const FeatureMatch& m = pair.geometry.inlier_matches[k];
      // Wrong point, but within 4 px of the epipolar line after undistortion.
      EXPECT_NE(im1.points2D[m.point2D_idx1].point3D_id, im2.points2D[m.point2D_idx2].point3D_id);
      EXPECT_LT(EpipolarDistance(pair.geometry.F, Undistort(camera, im1.points2D[m.point2D_idx1].xy),
                                 Undistort(camera, im2.points2D[m.point2D_idx2].xy)),
                4.0 + 1e-6);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100u);

  options.epipolar_outlier_fraction = 0;
  options.random_outlier_fraction = 0.2;
  const SyntheticDatabase random = SynthesizeDatabase(options);
  EXPECT_NEAR(static_cast<double>(random.NumOutliers()) / random.NumMatches(), 0.2, 0.02);
  // Random outliers are mostly far from the epipolar line.
  size_t far = 0, total = 0;
  for (const auto& pair : random.pairs) {
    const Image& im1 = random.ground_truth.GetImage(pair.image_id1);
    const Image& im2 = random.ground_truth.GetImage(pair.image_id2);
    for (size_t k = 0; k < pair.is_outlier.size(); ++k) {
      if (!pair.is_outlier[k]) continue;
      const FeatureMatch& m = pair.geometry.inlier_matches[k];
      far += EpipolarDistance(pair.geometry.F, Undistort(camera, im1.points2D[m.point2D_idx1].xy),
                              Undistort(camera, im2.points2D[m.point2D_idx2].xy)) > 10.0;
      ++total;
    }
  }
  EXPECT_GT(far, total * 8 / 10);
}

TEST(SyntheticDatabase, MultiCameraPriorFocalAndNeighbors) {
  SyntheticDatabaseOptions options = SmallOptions();
  options.multi_camera = true;
  options.prior_focal_length = true;
  options.max_num_neighbors = 3;
  options.write_relative_pose = true;
  options.write_descriptors = true;
  const SyntheticDatabase scene = SynthesizeDatabase(options);
  ASSERT_EQ(scene.cameras.size(), 2u);
  EXPECT_DOUBLE_EQ(scene.cameras[0].params[0], 900.0);
  EXPECT_DOUBLE_EQ(scene.cameras[1].params[0], 700.0);
  EXPECT_TRUE(scene.cameras[1].has_prior_focal_length);
  EXPECT_DOUBLE_EQ(scene.ground_truth.GetCamera(2).params[3], -0.08);
  EXPECT_EQ(scene.images[0].name, "a/img_0000.jpg");
  EXPECT_EQ(scene.images[1].name, "b/img_0001.jpg");
  EXPECT_EQ(scene.images[1].camera_id, 2u);
  // A ring of 16 with 3 neighbours (symmetrised): only nearby pairs.
  for (const auto& pair : scene.pairs) {
    const int gap = std::min<int>(pair.image_id2 - pair.image_id1, 16 - (pair.image_id2 - pair.image_id1));
    EXPECT_LE(gap, 3);
    EXPECT_EQ(pair.geometry.config, TwoViewGeometryConfig::kCalibrated);
    // E agrees with the relative pose written in qvec/tvec.
    const Rigid3d rel(QuaternionFromQvec(pair.geometry.qvec), pair.geometry.tvec);
    const Rigid3d expected = scene.ground_truth.GetImage(pair.image_id2).cam_from_world *
                             scene.ground_truth.GetImage(pair.image_id1).cam_from_world.Inverse();
    EXPECT_LT(rel.rotation.angularDistance(expected.rotation), 1e-9);
    EXPECT_NEAR(rel.translation.dot(expected.translation.normalized()), 1.0, 1e-9);
  }
  EXPECT_GE(scene.pairs.size(), 16u * 3 / 2);
  // Descriptors: one row per keypoint, RootSIFT-like norm; the same point looks alike.
  ASSERT_EQ(scene.descriptors.size(), 16u);
  ASSERT_EQ(static_cast<size_t>(scene.descriptors[0].rows()), scene.keypoints[0].size());
  const Eigen::VectorXf d0 = scene.descriptors[0].row(0).cast<float>();
  EXPECT_NEAR(d0.norm(), 512, 8);
  const auto& m = scene.pairs[0].geometry.inlier_matches[0];
  const Eigen::VectorXf a = scene.descriptors[scene.pairs[0].image_id1 - 1].row(m.point2D_idx1).cast<float>();
  const Eigen::VectorXf b = scene.descriptors[scene.pairs[0].image_id2 - 1].row(m.point2D_idx2).cast<float>();
  const Eigen::VectorXf c = scene.descriptors[scene.pairs[0].image_id2 - 1]
                                .row((m.point2D_idx2 + 1) % scene.keypoints[scene.pairs[0].image_id2 - 1].size())
                                .cast<float>();
  EXPECT_LT((a - b).norm(), 0.5f * (a - c).norm());
}

TEST(SyntheticDatabase, WritesDatabaseAndGroundTruthModel) {
  testing::TempDir dir;
  SyntheticDatabaseOptions options = SmallOptions();
  options.write_raw_matches = true;
  options.write_descriptors = true;
  options.random_outlier_fraction = 0.02;
  const SyntheticDatabase scene =
      SynthesizeDatabaseFiles(options, dir.File("database.db"), dir.File("gt/sparse"));
  Database database(dir.File("database.db"), /*create=*/false);
  EXPECT_EQ(database.NumCameras(), 1u);
  EXPECT_EQ(database.NumImages(), 16u);
  size_t num_keypoints = 0;
  for (const auto& k : scene.keypoints) num_keypoints += k.size();
  EXPECT_EQ(database.NumKeypoints(), num_keypoints);
  EXPECT_EQ(database.NumDescriptors(), num_keypoints);
  EXPECT_EQ(database.NumVerifiedPairs(), scene.pairs.size());
  EXPECT_EQ(database.NumMatchedPairs(), scene.pairs.size());
  const Camera camera = database.ReadCamera(1);
  EXPECT_EQ(camera.model_id, CameraModelId::kSimpleRadial);
  EXPECT_DOUBLE_EQ(camera.params[0], 1200.0);
  EXPECT_EQ(database.ReadImage(5).name, "img_0004.jpg");
  const FeatureKeypoints kp = database.ReadKeypoints(5);
  ASSERT_EQ(kp.size(), scene.keypoints[4].size());
  EXPECT_EQ(kp[7].x, scene.keypoints[4][7].x);
  const auto& pair = scene.pairs[scene.pairs.size() / 2];
  // Read in reverse order: the io layer swaps and transposes.
  const TwoViewGeometry g = database.ReadTwoViewGeometry(pair.image_id2, pair.image_id1);
  ASSERT_EQ(g.inlier_matches.size(), pair.geometry.inlier_matches.size());
  EXPECT_EQ(g.inlier_matches[3].point2D_idx2, pair.geometry.inlier_matches[3].point2D_idx1);
  EXPECT_LT((g.F - pair.geometry.F.transpose()).norm(), 1e-15);
  EXPECT_EQ(g.config, TwoViewGeometryConfig::kUncalibrated);

  const Reconstruction gt = ReadModel(dir.File("gt/sparse"));
  EXPECT_EQ(gt.NumImages(), 16u);
  EXPECT_EQ(gt.NumPoints3D(), scene.ground_truth.NumPoints3D());
  EXPECT_DOUBLE_EQ(gt.GetCamera(1).params[0], 900.0);
  EXPECT_NEAR(gt.ComputeMeanReprojectionError(), scene.ground_truth.ComputeMeanReprojectionError(), 1e-6);
  EXPECT_LT(gt.ComputeMeanReprojectionError(), 1.0);
}

}  // namespace
}  // namespace salientgs
