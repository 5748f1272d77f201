// Focal vote on view graphs of synthetic two-view geometry: the degeneracy gate must keep the DB focal for
// object-centred cameras and must not reject a generic configuration.
#include "colmap_ext/global_sfm/intrinsics.h"

#include "colmap_ext/global_sfm/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

namespace salientgs {
namespace {

constexpr double kTrueFocal = 1111.0;  // lego's focal at 800 x 800
constexpr double kDbFocal = 960.0;     // COLMAP's 1.2 max(w, h) without EXIF

struct Camera {
  Eigen::Matrix3d R;  // world to camera
  Eigen::Vector3d c;  // centre
};

Eigen::Matrix3d LookAt(const Eigen::Vector3d& c, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - c).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();
  Eigen::Matrix3d R;
  R.row(0) = x;
  R.row(1) = z.cross(x);
  R.row(2) = z;
  return R;
}

// One 800 x 800 camera group; a pair for every two cameras whose optical axes
// are less than 70 deg apart, its F fitted (as after the re-fit stage) to the
// projections of the scene points with Gaussian pixel noise.
ViewGraph MakeGraph(const std::vector<Camera>& cameras, const std::vector<Eigen::Vector3d>& points,
                    double pixel_noise, std::mt19937* rng) {
  ViewGraph graph;
  CameraGroup group;
  group.camera_id = 1;
  group.width = group.height = 800;
  group.cx = group.cy = 400;
  group.db_focal_length = group.focal_length = kDbFocal;
  group.norm_scale = 1.0 / std::hypot(group.cx, group.cy);
  Eigen::Matrix3d K;
  K << kTrueFocal, 0, group.cx, 0, kTrueFocal, group.cy, 0, 0, 1;
  std::normal_distribution<double> normal(0.0, pixel_noise);
  const auto project = [&](const Camera& camera, const Eigen::Vector3d& X, Eigen::Vector2d* xy) {
    const Eigen::Vector3d x = K * (camera.R * (X - camera.c));
    *xy = x.hnormalized() + Eigen::Vector2d(normal(*rng), normal(*rng));
    return x(2) > 0 && xy->minCoeff() >= 0 && xy->maxCoeff() < 800;
  };
  for (size_t i = 0; i < cameras.size(); ++i) {
    SfmImage image;
    image.image_id = static_cast<image_t>(i + 1);
    image.group = 0;
    graph.images.push_back(image);
    group.image_idxs.push_back(static_cast<int>(i));
  }
  graph.groups.push_back(group);
  for (size_t i = 0; i < cameras.size(); ++i) {
    for (size_t j = i + 1; j < cameras.size(); ++j) {
      const Camera& a = cameras[i];
      const Camera& b = cameras[j];
      if (a.R.row(2).dot(b.R.row(2)) < std::cos(70.0 * M_PI / 180.0)) continue;
      std::vector<Eigen::Vector2d> points1, points2;
      for (const Eigen::Vector3d& X : points) {
        Eigen::Vector2d xy1, xy2;
        if (project(a, X, &xy1) && project(b, X, &xy2)) {
          points1.push_back(xy1);
          points2.push_back(xy2);
        }
      }
      if (points1.size() < 50) continue;
      ImagePair pair;
      pair.image_idx1 = static_cast<int>(i);
      pair.image_idx2 = static_cast<int>(j);
      pair.type = PairType::kEpipolar;
      pair.matrix = FitFundamentalMatrixIrls(points1, points2, Eigen::Matrix3d::Zero(), 3);
      graph.pairs.push_back(pair);
    }
  }
  return graph;
}

// Cameras on a hemisphere aimed at its centre (NeRF-synthetic style): every
// pair's optical axes meet at a point equidistant from both centres, the
// two-view focal degeneracy; the ungated vote gave 171 px (133 deg FOV) here
// and 155 px on lego.
TEST(FocalVote, ObjectCentredCamerasKeepTheDatabaseFocal) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> azimuth(0.0, 2.0 * M_PI), elevation(0.2, 1.2), unit(-1.0, 1.0);
  std::vector<Camera> cameras(40);
  for (Camera& camera : cameras) {
    const double az = azimuth(rng), el = elevation(rng);
    camera.c = 4.0 * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    camera.R = LookAt(camera.c, Eigen::Vector3d::Zero());
  }
  std::vector<Eigen::Vector3d> points(300);  // the object: a unit ball
  for (Eigen::Vector3d& X : points) {
    do X = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    while (X.norm() > 1.0);
  }
  ViewGraph graph = MakeGraph(cameras, points, 0.5, &rng);
  ASSERT_GT(graph.pairs.size(), 100u);
  EstimateFocalLengths(IntrinsicsOptions(), &graph);
  EXPECT_EQ(graph.groups[0].focal_length, kDbFocal);
}

// A generic capture (cameras scattered in front of the scene, each aimed at its
// own point) still gets its focal from the vote.
TEST(FocalVote, GenericCamerasGetTheTrueFocal) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Camera> cameras(20);
  for (Camera& camera : cameras) {
    camera.c = Eigen::Vector3d(2.0 * unit(rng), -6.0 + 1.5 * unit(rng), 0.5 * unit(rng));
    camera.R = LookAt(camera.c, Eigen::Vector3d(1.5 * unit(rng), 1.5 * unit(rng), 0.8 * unit(rng)));
  }
  std::vector<Eigen::Vector3d> points(300);  // a deep scene in front of them
  for (Eigen::Vector3d& X : points) X = Eigen::Vector3d(3.0 * unit(rng), 2.0 * unit(rng), 1.5 * unit(rng));
  ViewGraph graph = MakeGraph(cameras, points, 0.5, &rng);
  ASSERT_GT(graph.pairs.size(), 50u);
  EstimateFocalLengths(IntrinsicsOptions(), &graph);
  EXPECT_NEAR(graph.groups[0].focal_length, kTrueFocal, 0.01 * kTrueFocal);
}

// The pair ranking of the searches: a camera turning on the spot (a homography,
// however large the image motion) scores about the noise, a translated one its parallax.
TEST(PairInformation, RanksParallaxNotImageMotion) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  Eigen::Matrix3d K;
  K << kTrueFocal, 0, 400, 0, kTrueFocal, 400, 0, 0, 1;
  const Camera reference{Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
  const Camera turned{Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d::Zero()};
  const Camera moved{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0, 0)};
  ViewGraph graph;
  graph.images.resize(3);
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d X(2.0 * unit(rng), 2.0 * unit(rng), 5.0 + 2.0 * unit(rng));  // a deep scene
    for (int i = 0; i < 3; ++i) {
      const Camera& camera = i == 0 ? reference : i == 1 ? turned : moved;
      const Eigen::Vector2d xy = (K * (camera.R * (X - camera.c))).hnormalized();
      graph.images[i].keypoints.push_back(xy + Eigen::Vector2d(noise(rng), noise(rng)));
    }
  }
  ImagePair rotation_only, translation;
  rotation_only.image_idx1 = translation.image_idx1 = 0;
  rotation_only.image_idx2 = 1;
  translation.image_idx2 = 2;
  for (int k = 0; k < 400; ++k) {
    rotation_only.matches.emplace_back(k, k);
    translation.matches.emplace_back(k, k);
  }
  const double sqrt_n = std::sqrt(400.0);
  EXPECT_LT(PairInformation(graph, rotation_only), 1.5 * sqrt_n);  // parallax below 1.5 px (noise 0.5 px)
  EXPECT_GT(PairInformation(graph, translation), 10.0 * sqrt_n);
  ImagePair too_few = translation;
  too_few.matches.resize(7);
  EXPECT_EQ(PairInformation(graph, too_few), 0.0);
}

}  // namespace
}  // namespace salientgs
