// Resection (stage 9b): the P3P solver, its RANSAC, and the registration of
// left-over images into a model, on hand-made scenes with known poses; and the
// mapper on a synthetic database where one image has no usable relative pose.
#include "colmap_ext/global_sfm/resection.h"

#include <algorithm>
#include <functional>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "colmap_ext/global_sfm/absolute_pose.h"
#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/io/rigid3.h"
#include "colmap_ext/synthetic/synthetic_database.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

Rigid3d RandomPose(std::mt19937* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Rigid3d pose;
  const Eigen::Vector3d w(normal(*rng), normal(*rng), normal(*rng));
  pose.rotation = Eigen::Quaterniond(RotationExp(w)).normalized();
  pose.translation = Eigen::Vector3d(normal(*rng), normal(*rng), 6.0 + normal(*rng));
  return pose;
}

// A point in front of the camera, in world coordinates.
Eigen::Vector3d PointSeenBy(const Rigid3d& pose, std::mt19937* rng) {
  std::uniform_real_distribution<double> xy(-0.6, 0.6), depth(3.0, 9.0);
  const double z = depth(*rng);
  const Eigen::Vector3d in_camera(xy(*rng) * z, xy(*rng) * z, z);
  return pose.Inverse() * in_camera;
}

double RotationErrorDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return RotationAngle(a.toRotationMatrix() * b.toRotationMatrix().transpose()) * 180.0 / M_PI;
}

TEST(SolveP3P, OneSolutionIsTheTruePose) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    const Rigid3d truth = RandomPose(&rng);
    std::array<Eigen::Vector3d, 3> points, bearings;
    for (int k = 0; k < 3; ++k) {
      points[k] = PointSeenBy(truth, &rng);
      bearings[k] = (truth * points[k]).normalized();
    }
    const std::vector<Rigid3d> poses = SolveP3P(bearings, points);
    ASSERT_FALSE(poses.empty()) << "trial " << trial;
    ASSERT_LE(poses.size(), 4u);
    double best = 1e9;
    for (const Rigid3d& pose : poses) {
      best = std::min(best, RotationErrorDeg(pose.rotation, truth.rotation) +
                                (pose.translation - truth.translation).norm());
      // Every solution puts the three points on their rays.
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d x = pose * points[k];
        EXPECT_GT(x.z(), 0);
        EXPECT_NEAR(x.normalized().dot(bearings[k]), 1.0, 1e-8);
      }
    }
    EXPECT_LT(best, 1e-6) << "trial " << trial;
  }
}

TEST(SolveP3P, CoincidentPointsGiveNoPose) {
  const std::array<Eigen::Vector3d, 3> points = {Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0, 0, 5),
                                                 Eigen::Vector3d(2, 0, 5)};
  const std::array<Eigen::Vector3d, 3> bearings = {points[0].normalized(), points[1].normalized(),
                                                   points[2].normalized()};
  EXPECT_TRUE(SolveP3P(bearings, points).empty());
}

TEST(EstimateAbsolutePose, FindsThePoseAmongOutliers) {
  std::mt19937 rng(2);
  const double focal = 800.0;
  for (int trial = 0; trial < 5; ++trial) {
    const Rigid3d truth = RandomPose(&rng);
    std::normal_distribution<double> noise(0.0, 0.5 / focal);
    std::uniform_real_distribution<double> anywhere(-0.6, 0.6);
    std::vector<Eigen::Vector2d> normalized;
    std::vector<Eigen::Vector3d> points;
    std::vector<char> is_inlier;
    for (int k = 0; k < 200; ++k) {
      points.push_back(PointSeenBy(truth, &rng));
      const Eigen::Vector3d x = truth * points.back();
      const bool outlier = k % 2 == 1;  // half of them
      normalized.push_back(outlier ? Eigen::Vector2d(anywhere(rng), anywhere(rng))
                                   : Eigen::Vector2d(x.head<2>() / x.z() + Eigen::Vector2d(noise(rng), noise(rng))));
      is_inlier.push_back(!outlier);
    }
    AbsolutePoseRansacOptions options;
    options.max_error = 4.0 / focal;
    options.seed = trial;
    const AbsolutePoseRansacResult result = EstimateAbsolutePose(options, normalized, points);
    ASSERT_TRUE(result.success);
    EXPECT_LT(RotationErrorDeg(result.pose.rotation, truth.rotation), 0.05);
    EXPECT_LT((result.pose.translation - truth.translation).norm(), 0.01 * truth.translation.norm());
    int agree = 0;
    for (size_t k = 0; k < points.size(); ++k) agree += result.inliers[k] == is_inlier[k] ? 1 : 0;
    EXPECT_GE(agree, 195);  // a random outlier can fall within 4 px
    EXPECT_GE(result.num_inliers, 100);
    EXPECT_LT(result.num_trials, options.max_num_trials);  // stops early at 50 % inliers
  }
}

TEST(EstimateAbsolutePose, ManyCorrespondencesAtALowInlierRatio) {
  // 3000 correspondences, 12 % right: the first hypotheses have a handful of
  // inliers, whose trial count overflows an int; it must still search on.
  std::mt19937 rng(4);
  const Rigid3d truth = RandomPose(&rng);
  std::uniform_real_distribution<double> anywhere(-0.6, 0.6);
  std::vector<Eigen::Vector2d> normalized;
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 3000; ++k) {
    points.push_back(PointSeenBy(truth, &rng));
    const Eigen::Vector3d x = truth * points.back();
    normalized.push_back(k % 25 < 3 ? Eigen::Vector2d(x.head<2>() / x.z()) : Eigen::Vector2d(anywhere(rng), anywhere(rng)));
  }
  AbsolutePoseRansacOptions options;
  options.max_error = 2.0 / 800.0;
  const AbsolutePoseRansacResult result = EstimateAbsolutePose(options, normalized, points);
  ASSERT_TRUE(result.success);
  EXPECT_GE(result.num_inliers, 360);
  EXPECT_LT(RotationErrorDeg(result.pose.rotation, truth.rotation), 0.01);
  EXPECT_GT(result.num_trials, 100);
}

TEST(EstimateAbsolutePose, TooFewCorrespondencesFail) {
  EXPECT_FALSE(EstimateAbsolutePose({}, {Eigen::Vector2d::Zero()}, {Eigen::Vector3d(0, 0, 1)}).success);
}

// Six cameras on an arc around 300 points (a narrow view: the cube spans
// ~200 px, so poses are good to ~0.05 deg at 0.3 px noise), one camera group (focal 600,
// 800x600, no distortion), pairs matched (a fraction of them wrongly); the
// model holds every image but those `left_out`, with the points and their tracks.
struct ResectionScene {
  ViewGraph graph;
  Reconstruction model;
  std::vector<Rigid3d> truth;  // cam_from_world
};

// Each image lists its keypoints in its own (shuffled) order. Pairs for which
// drop_pair(i, j) holds are not matched.
ResectionScene MakeScene(const std::vector<int>& left_out, double wrong_match_fraction,
                         const std::function<bool(int, int)>& drop_pair = nullptr) {
  ResectionScene scene;
  std::mt19937 rng(3);
  const int num_images = 6, num_points = 300;
  CameraGroup group;
  group.camera_id = 1;
  group.width = 800;
  group.height = 600;
  group.cx = 400;
  group.cy = 300;
  group.focal_length = 600;
  group.estimate_distortion = false;
  scene.graph.groups.push_back(group);
  const Camera camera = Camera::Create(1, CameraModelId::kSimplePinhole, 600, 800, 600);
  scene.model.AddCamera(camera);
  std::uniform_real_distribution<double> cube(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points(num_points);
  for (Eigen::Vector3d& p : points) p = Eigen::Vector3d(cube(rng), cube(rng), cube(rng));
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<std::vector<int>> keypoint_of(num_images, std::vector<int>(num_points, -1));
  for (int i = 0; i < num_images; ++i) {
    const double angle = (i - 2.5) * 0.2;
    Rigid3d pose;
    pose.rotation = Eigen::Quaterniond(RotationExp(Eigen::Vector3d(0, angle, 0))).normalized();
    pose.translation = Eigen::Vector3d(0, 0, 6.0);  // centre at -R^T t: on a circle of radius 6
    scene.truth.push_back(pose);
    SfmImage image;
    image.image_id = i + 1;
    image.name = "image" + std::to_string(i) + ".png";
    image.group = 0;
    const bool is_left_out = std::find(left_out.begin(), left_out.end(), i) != left_out.end();
    image.registered = !is_left_out;
    image.rotation = pose.rotation.toRotationMatrix();
    image.center = pose.Center();
    std::vector<int> order(num_points);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    for (int p : order) {
      const Eigen::Vector3d x = pose * points[p];
      const Eigen::Vector2d xy = 600.0 * x.head<2>() / x.z() + Eigen::Vector2d(400, 300);
      keypoint_of[i][p] = static_cast<int>(image.keypoints.size());
      image.keypoints.push_back(xy + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    image.undistorted = image.keypoints;
    scene.graph.groups[0].image_idxs.push_back(i);
    scene.graph.images.push_back(image);
  }
  std::uniform_int_distribution<int> any_point(0, num_points - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < num_images; ++i) {
    for (int j = i + 1; j < num_images; ++j) {
      if (drop_pair && drop_pair(i, j)) continue;
      ImagePair pair;
      pair.image_idx1 = i;
      pair.image_idx2 = j;
      for (int p = 0; p < num_points; ++p) {
        const int q = unit(rng) < wrong_match_fraction ? any_point(rng) : p;
        pair.matches.emplace_back(keypoint_of[i][p], keypoint_of[j][q]);
      }
      scene.graph.pairs.push_back(pair);
    }
  }
  for (int i = 0; i < num_images; ++i) {
    if (!scene.graph.images[i].registered) continue;
    Image image;
    image.image_id = i + 1;
    image.name = scene.graph.images[i].name;
    image.camera_id = 1;
    image.cam_from_world = scene.truth[i];
    for (const Eigen::Vector2d& xy : scene.graph.images[i].keypoints) image.points2D.push_back({xy});
    scene.model.AddImage(image);
  }
  for (int p = 0; p < num_points; ++p) {
    Point3D point;
    point.xyz = points[p];
    for (int i = 0; i < num_images; ++i) {
      if (scene.graph.images[i].registered) point.track.push_back({static_cast<image_t>(i + 1), static_cast<point2D_t>(keypoint_of[i][p])});
    }
    scene.model.LinkTrack(scene.model.AddPoint3D(point));
  }
  return scene;
}

TEST(RegisterLeftOverImages, RegistersTheLeftOutImageAccurately) {
  ResectionScene scene = MakeScene(/*left_out=*/{3}, /*wrong_match_fraction=*/0.2);
  ResectionSummary summary;
  RegisterLeftOverImages({}, &scene.graph, &scene.model, &summary);
  EXPECT_EQ(summary.num_candidates, 1);
  ASSERT_EQ(summary.num_registered, 1);
  ASSERT_TRUE(scene.model.ExistsImage(4));
  scene.model.Verify();
  const Image& image = scene.model.GetImage(4);
  EXPECT_LT(RotationErrorDeg(image.cam_from_world.rotation, scene.truth[3].rotation), 0.1);
  EXPECT_LT((image.cam_from_world.translation - scene.truth[3].translation).norm(), 0.01);
  // Each of the 300 points gets one observation (the right keypoint: wrong
  // matches are outliers or lose to the right one).
  EXPECT_GE(summary.num_observations_added, 290u);
  EXPECT_LE(summary.num_observations_added, 300u);
  EXPECT_EQ(image.NumPoints3D(), summary.num_observations_added);
  EXPECT_TRUE(scene.graph.images[3].registered);
  EXPECT_NEAR((scene.graph.images[3].center - scene.truth[3].Center()).norm(), 0.0, 0.01);
}

TEST(RegisterLeftOverImages, NeedsEnoughInliers) {
  ResectionScene scene = MakeScene({3}, 0.2);
  ResectionOptions options;
  options.min_num_inliers = 1000;  // more than the correspondences
  ResectionSummary summary;
  RegisterLeftOverImages(options, &scene.graph, &scene.model, &summary);
  EXPECT_EQ(summary.num_registered, 0);
  EXPECT_FALSE(scene.model.ExistsImage(4));
  EXPECT_FALSE(scene.graph.images[3].registered);
}

TEST(RegisterLeftOverImages, AcceptsOnlyPosesWithEnoughInlierRatio) {
  // 60 % wrong matches: each keypoint of the left-out image reaches its point
  // through 5 images and ~3 wrong points, so ~25 % of the correspondences are right.
  for (const double min_ratio : {0.5, 0.1}) {
    ResectionScene scene = MakeScene({3}, 0.6);
    ResectionOptions options;
    options.min_inlier_ratio = min_ratio;
    ResectionSummary summary;
    RegisterLeftOverImages(options, &scene.graph, &scene.model, &summary);
    EXPECT_EQ(summary.num_registered, min_ratio < 0.25 ? 1 : 0) << "min_inlier_ratio " << min_ratio;
    if (summary.num_registered == 1) {
      const Image& image = scene.model.GetImage(4);
      EXPECT_LT(RotationErrorDeg(image.cam_from_world.rotation, scene.truth[3].rotation), 0.1);
      scene.model.Verify();
    }
  }
}

TEST(RegisterLeftOverImages, ImagesReachableOnlyThroughAResectedImageFollow) {
  // Image 5 is matched to image 3 only, and image 3 is left out too: 5 has no
  // correspondence until 3 is registered and its observations join the tracks.
  ResectionScene scene = MakeScene({3, 5}, 0.1, [](int i, int j) { return j == 5 && i != 3; });
  ResectionSummary summary;
  RegisterLeftOverImages({}, &scene.graph, &scene.model, &summary);
  EXPECT_EQ(summary.num_candidates, 2);
  ASSERT_EQ(summary.num_registered, 2);
  scene.model.Verify();
  for (const int i : {3, 5}) {
    const Image& image = scene.model.GetImage(i + 1);
    EXPECT_LT(RotationErrorDeg(image.cam_from_world.rotation, scene.truth[i].rotation), 0.1);
  }
  ResectionOptions one_round;
  one_round.max_num_rounds = 1;
  ResectionScene again = MakeScene({3, 5}, 0.1, [](int i, int j) { return j == 5 && i != 3; });
  RegisterLeftOverImages(one_round, &again.graph, &again.model, &summary);
  EXPECT_EQ(summary.num_registered, 1);
  EXPECT_FALSE(again.model.ExistsImage(6));
}

TEST(RegisterLeftOverImages, SkipsImagesOfCamerasWithoutRegisteredImages) {
  ResectionScene scene = MakeScene({3}, 0.0);
  scene.graph.groups.push_back(scene.graph.groups[0]);
  scene.graph.images[3].group = 1;  // its intrinsics were never estimated
  ResectionSummary summary;
  RegisterLeftOverImages({}, &scene.graph, &scene.model, &summary);
  EXPECT_EQ(summary.num_candidates, 0);
  EXPECT_FALSE(scene.model.ExistsImage(4));
}

TEST(ResectionOptions, Check) {
  ResectionOptions options;
  EXPECT_TRUE(options.Check());
  options.min_num_inliers = 3;
  EXPECT_FALSE(options.Check());
  options = ResectionOptions();
  options.max_error = 0;
  EXPECT_FALSE(options.Check());
}

// Mapper level: every pair of one image keeps only 15 of its verified matches,
// enough for the reader and one fewer than a usable relative pose needs
// (real pairs like that: weak texture, short baselines), so the image joins no
// component. Its matches still reach points of the model: resection must
// register it, where it belongs.
TEST(FirstOrderMapperResection, RegistersAnImageWithoutUsableRelativePoses) {
  testing::TempDir dir;
  SyntheticDatabaseOptions scene_options;
  scene_options.num_images = 30;
  scene_options.num_points = 3000;
  const SyntheticDatabase scene = SynthesizeDatabaseFiles(scene_options, dir.File("database.db"), "");
  const image_t broken = 7;
  FirstOrderMapperOptions options;
  ASSERT_LE(options.read.min_num_inliers, 15);
  ASSERT_EQ(options.relative_pose.min_num_inliers, 16);
  {
    Database database(dir.File("database.db"), /*create=*/false);
    int num_pairs = 0;
    for (auto& [pair_id, geometry] : database.ReadTwoViewGeometries()) {
      const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
      if (id1 != broken && id2 != broken) continue;
      ASSERT_GT(geometry.inlier_matches.size(), 15u);
      geometry.inlier_matches.resize(15);
      database.DeleteTwoViewGeometry(id1, id2);
      database.WriteTwoViewGeometry(id1, id2, geometry);
      ++num_pairs;
    }
    ASSERT_GE(num_pairs, 5);
  }
  const std::string broken_name = scene.images[broken - 1].name;
  options.resection.enabled = false;
  FirstOrderMapperSummary without;
  const Reconstruction left_out = RunFirstOrderMapping(dir.File("database.db"), options, &without);
  ASSERT_EQ(left_out.FindImageWithName(broken_name), nullptr) << "the scene no longer tests resection";
  EXPECT_EQ(without.num_resected_images, 0);

  options.resection.enabled = true;
  FirstOrderMapperSummary with;
  const Reconstruction model = RunFirstOrderMapping(dir.File("database.db"), options, &with);
  model.Verify();
  EXPECT_EQ(with.num_resected_images, 1);
  ASSERT_NE(model.FindImageWithName(broken_name), nullptr);
  EXPECT_EQ(model.NumImages(), static_cast<size_t>(scene_options.num_images));
  const PoseEvaluation eval = EvaluatePoses(model, scene.ground_truth);
  EXPECT_EQ(eval.num_registered, scene_options.num_images);
  EXPECT_LT(eval.max_rotation_error, 0.1);
  EXPECT_GE(model.FindImageWithName(broken_name)->NumPoints3D(), 30u);
}

}  // namespace
}  // namespace salientgs
