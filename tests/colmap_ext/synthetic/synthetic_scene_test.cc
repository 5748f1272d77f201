#include "colmap_ext/synthetic/synthetic_scene.h"

#include <gtest/gtest.h>


#include <cmath>
#include <map>
#include <random>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/synthetic/procedural_texture.h"
#include "colmap_ext/synthetic/ray_renderer.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

SyntheticSceneOptions TinyOptions() {
  SyntheticSceneOptions options;
  options.num_views = 6;
  options.width = 64;
  options.height = 48;
  options.num_points = 800;
  return options;
}

TEST(ProceduralTexture, IsDeterministicVariedAndNotPeriodic) {
  const uint32_t seed = 7;
  EXPECT_EQ(ProceduralAlbedo(Eigen::Vector2d(0.3, 1.7), seed), ProceduralAlbedo(Eigen::Vector2d(0.3, 1.7), seed));
  EXPECT_NE(ProceduralAlbedo(Eigen::Vector2d(0.3, 1.7), seed), ProceduralAlbedo(Eigen::Vector2d(0.3, 1.7), seed + 1));
  // Rich: values cover most of [0, 1] and neighbouring 1 cm samples differ.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-5, 5);
  double lo = 1, hi = 0, mean_step = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d st(u(rng), u(rng));
    const Eigen::Vector3d c = ProceduralAlbedo(st, seed);
    ASSERT_TRUE((c.array() >= 0).all() && (c.array() <= 1).all());
    lo = std::min(lo, c.minCoeff());
    hi = std::max(hi, c.maxCoeff());
    mean_step += (ProceduralAlbedo(st + Eigen::Vector2d(0.01, 0), seed) - c).norm() / 2000;
  }
  EXPECT_LT(lo, 0.1);
  EXPECT_GT(hi, 0.9);
  EXPECT_GT(mean_step, 0.005);
  // No repetition at the lattice periods of the layers: shifted patches differ.
  for (const double shift : {1.0, 0.3 * 10, 0.45 * 10, 2.0 / 1.5}) {
    double diff = 0;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector2d st(u(rng), u(rng));
      diff += (ProceduralAlbedo(st, seed) - ProceduralAlbedo(st + Eigen::Vector2d(shift, 0), seed)).norm() / 200;
    }
    EXPECT_GT(diff, 0.05) << "shift " << shift;
  }
}

TEST(ProceduralTexture, ValueNoiseIsContinuousAndBounded) {
  for (double x = -3; x < 3; x += 0.0173) {
    const double a = ValueNoise(x, 0.37, 3), b = ValueNoise(x + 1e-6, 0.37, 3);
    ASSERT_LE(std::abs(a), 1.0);
    ASSERT_LT(std::abs(a - b), 1e-4);
  }
}

TEST(SceneGeometry, RayHitsBoxCylinderAndGround) {
  SceneGeometry geometry;
  geometry.AddGroundPlane(3, 1);
  geometry.AddBox(Eigen::Vector2d(0, 0), Eigen::Vector3d(0.5, 0.5, 0.5), 0.0, 2);
  geometry.AddCylinder(Eigen::Vector2d(2, 0), 0.25, 1.0, 3);
  EXPECT_EQ(geometry.NumRectangles(), 6u);
  EXPECT_NEAR(geometry.TotalArea(), 36 + 5 + 2 * M_PI * 0.25 + M_PI * 0.0625, 1e-12);
  // Straight down onto the box top (z = 1).
  auto hit = geometry.Intersect(Eigen::Vector3d(0.1, 0.2, 5), Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 4.0, 1e-12);
  EXPECT_NEAR(hit->normal.z(), 1.0, 1e-12);
  // Horizontally onto the box's -x face at x = -0.5.
  hit = geometry.Intersect(Eigen::Vector3d(-3, 0.1, 0.5), Eigen::Vector3d(1, 0, 0));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->point.x(), -0.5, 1e-12);
  EXPECT_NEAR(hit->normal.x(), -1.0, 1e-12);
  // Onto the cylinder side from +x.
  hit = geometry.Intersect(Eigen::Vector3d(4, 0, 0.5), Eigen::Vector3d(-1, 0, 0));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->point.x(), 2.25, 1e-12);
  // The ground beside everything; the sky above.
  hit = geometry.Intersect(Eigen::Vector3d(-2, -2, 1), Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 1.0, 1e-12);
  EXPECT_FALSE(geometry.Intersect(Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0, 0, 1)));
  // Samples lie on a surface: a ray towards each from outside hits it (or something nearer).
  std::mt19937_64 rng(5);
  for (const SurfaceSample& s : geometry.SampleSurface(300, &rng)) {
    const Eigen::Vector3d origin = s.point + 0.5 * s.normal;
    const auto h = geometry.Intersect(origin, -s.normal);
    ASSERT_TRUE(h);
    EXPECT_LE(h->t, 0.5 + 1e-9);
  }
}

TEST(SyntheticScene, OptionsCheck) {
  EXPECT_TRUE(SyntheticSceneOptions().Check());
  SyntheticSceneOptions options;
  options.image_format = static_cast<SyntheticImageFormat>(5);  // no name: only a cast makes one
  EXPECT_FALSE(options.Check());
  options = SyntheticSceneOptions();
  options.num_views = 1;
  EXPECT_FALSE(options.Check());
  options = SyntheticSceneOptions();
  options.num_boxes = 200;  // cannot fit
  EXPECT_THROW(SynthesizeSceneLayout(options), Error);
}

TEST(SyntheticScene, GroundTruthIsAConsistentModelLookingAtTheScene) {
  const SyntheticSceneOptions options = TinyOptions();
  const SyntheticScene scene = SynthesizeSceneLayout(options);
  const Reconstruction& gt = scene.ground_truth;
  ASSERT_NO_THROW(gt.Verify());
  ASSERT_EQ(gt.NumImages(), 6u);
  EXPECT_GT(gt.NumPoints3D(), 200u);
  EXPECT_NEAR(gt.ComputeMeanReprojectionError(), 0.0, 1e-9);
  const Camera& camera = gt.GetCamera(1);
  EXPECT_EQ(camera.model_id, CameraModelId::kPinhole);
  EXPECT_NEAR(camera.FocalLengthX(), 32 / std::tan(M_PI / 6), 1e-9);
  for (const image_t id : gt.ImageIds()) {
    const Image& image = gt.GetImage(id);
    // Looks at the scene centre from the ring, the ground in the lower half.
    EXPECT_NEAR(image.ProjectionCenter().head<2>().norm(), options.ring_radius, 1e-9);
    const Eigen::Vector3d centre_in_cam = image.cam_from_world * Eigen::Vector3d(0, 0, options.look_at_height);
    EXPECT_LT(centre_in_cam.head<2>().norm() / centre_in_cam.z(), 0.05);
    EXPECT_GT(image.NumPoints3D(), 100u);
  }
}

TEST(SyntheticScene, GroundTruthPointsProjectOntoTheirRenderedSurface) {
  SyntheticSceneOptions options = TinyOptions();
  options.width = 160;
  options.height = 120;
  options.render.samples_per_axis = 1;
  const SyntheticScene scene = SynthesizeScene(options);
  const Reconstruction& gt = scene.ground_truth;
  const Camera& camera = gt.GetCamera(1);
  double color_error = 0, baseline_error = 0;
  size_t n = 0;
  std::mt19937 rng(2);
  for (const point3D_t id : gt.Point3DIds()) {
    const Point3D& point = gt.GetPoint3D(id);
    for (const TrackElement& e : point.track) {
      const Image& image = gt.GetImage(e.image_id);
      const Eigen::Vector2d xy = image.points2D[e.point2D_idx].xy;
      // The ray through the GT pixel position hits the GT point.
      Eigen::Vector3d origin, direction;
      PixelRay(camera, image.cam_from_world, xy, &origin, &direction);
      const auto hit = scene.geometry.Intersect(origin, direction);
      ASSERT_TRUE(hit);
      ASSERT_LT((hit->point - point.xyz).norm(), 1e-6);
      // The rendered pixel containing the projection has (about) the point's colour.
      const int col = static_cast<int>(xy.x()), row = static_cast<int>(xy.y());
      const auto& rgb = scene.views[e.image_id - 1].rgb;
      const size_t off = (static_cast<size_t>(row) * options.width + col) * 3;
      const size_t other = (std::uniform_int_distribution<size_t>(0, options.width * options.height - 1)(rng)) * 3;
      for (int c = 0; c < 3; ++c) {
        color_error += std::abs(rgb[off + c] - point.color(c));
        baseline_error += std::abs(rgb[other + c] - point.color(c));
      }
      ++n;
    }
  }
  ASSERT_GT(n, 500u);
  color_error /= 3 * n;
  baseline_error /= 3 * n;
  // Half a pixel of offset on a busy texture leaves some difference, far below chance.
  EXPECT_LT(color_error, 0.4 * baseline_error) << color_error << " vs " << baseline_error;
  EXPECT_LT(color_error, 30.0);
}

TEST(SyntheticScene, WritesImagesAndTextModel) {
  testing::TempDir dir;
  SyntheticSceneOptions options = TinyOptions();
  options.image_format = SyntheticImageFormat::kJpg;
  const SyntheticScene scene = SynthesizeScene(options);
  WriteSyntheticScene(scene, dir.path(), options);
  const std::vector<std::string> names = ListFileNames(dir.File("images"));
  ASSERT_EQ(names.size(), 6u);
  EXPECT_EQ(names[0], "view_000.jpg");
  const Bitmap bitmap = ReadBitmap(JoinPaths(dir.File("images"), names[2]), 3);
  const int w = bitmap.width, h = bitmap.height;
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 48);
  ASSERT_EQ(bitmap.data.size(), scene.views[2].rgb.size());
  double diff = 0;
  for (int k = 0; k < w * h * 3; ++k) diff += std::abs(int(bitmap.data[k]) - int(scene.views[2].rgb[k]));
  EXPECT_LT(diff / (w * h * 3), 12.0);  // JPEG at quality 95
  EXPECT_TRUE(ExistsFile(dir.File("gt/cameras.txt")));
  EXPECT_TRUE(ExistsFile(dir.File("gt/images.txt")));
  EXPECT_TRUE(ExistsFile(dir.File("gt/points3D.txt")));
  const Reconstruction gt = ReadModel(dir.File("gt"));
  EXPECT_EQ(gt.NumImages(), 6u);
  EXPECT_EQ(gt.NumPoints3D(), scene.ground_truth.NumPoints3D());
  EXPECT_EQ(gt.GetImage(3).name, "view_002.jpg");
  EXPECT_LT((gt.GetImage(3).cam_from_world.translation - scene.ground_truth.GetImage(3).cam_from_world.translation)
                .norm(),
            1e-9);
  EXPECT_THROW(WriteRgbImage(dir.File("x.bmp"), 2, 2, std::vector<uint8_t>(12)), Error);
  EXPECT_THROW(WriteRgbImage(dir.File("x.png"), 2, 2, std::vector<uint8_t>(5)), Error);
}

// The grid path: a serpentine survey, neighbours one spacing apart, every camera facing +y and
// looking down, the field's objects in view, and only nearby views sharing points.
TEST(SyntheticScene, GridPathIsASerpentineSurveyWhoseViewsOverlapOnlyNearby) {
  SyntheticSceneOptions options;
  options.camera_path = SyntheticCameraPath::kGrid;
  options.num_views = 40;  // 7 columns, 6 rows
  options.width = 80;
  options.height = 60;
  options.num_points = 20000;
  const SyntheticScene scene = SynthesizeSceneLayout(options);
  const Reconstruction& gt = scene.ground_truth;
  ASSERT_NO_THROW(gt.Verify());
  ASSERT_EQ(gt.NumImages(), 40u);
  // About density x area objects: 5 faces per box, one cylinder per 4 objects.
  const double area = (6 * 0.8 + 8) * (5 * 0.8 + 12);
  const double objects = scene.geometry.NumCylinders() + (scene.geometry.NumRectangles() - 1) / 5.0;
  EXPECT_NEAR(objects, options.grid_object_density * area, 1.0);
  for (image_t id = 1; id < 40; ++id) {
    const Eigen::Vector3d a = gt.GetImage(id).ProjectionCenter(), b = gt.GetImage(id + 1).ProjectionCenter();
    // Consecutive views: one spacing apart along x within a row, along y at a row's end.
    EXPECT_NEAR((a - b).head<2>().norm(), options.grid_spacing, 1e-9) << "views " << id << ", " << id + 1;
  }
  const double max_tilt = (options.grid_pitch_degrees + options.grid_angle_jitter_degrees) * M_PI / 180;
  const double min_tilt = (options.grid_pitch_degrees - options.grid_angle_jitter_degrees) * M_PI / 180;
  for (const image_t id : gt.ImageIds()) {
    const Image& image = gt.GetImage(id);
    const Eigen::Vector3d forward = image.cam_from_world.rotation.conjugate() * Eigen::Vector3d(0, 0, 1);
    EXPECT_GT(forward.y(), 0.3) << "view " << id << " faces +y";
    EXPECT_LE(-forward.z(), std::sin(max_tilt) + 1e-9);
    EXPECT_GE(-forward.z(), std::sin(min_tilt) - 1e-9);
    EXPECT_GT(image.NumPoints3D(), 150u) << "view " << id;
  }
  // The overlaps are local: near views share points, views far apart on the field (a larger
  // grid, 12 x 12) rarely do.
  options.num_views = 144;
  options.num_points = 40000;
  const Reconstruction large = SynthesizeSceneLayout(options).ground_truth;
  std::map<std::pair<image_t, image_t>, int> shared;
  for (const point3D_t pid : large.Point3DIds()) {
    const auto& track = large.GetPoint3D(pid).track;
    for (size_t i = 0; i < track.size(); ++i) {
      for (size_t j = i + 1; j < track.size(); ++j) ++shared[std::minmax(track[i].image_id, track[j].image_id)];
    }
  }
  int near_pairs = 0, near_sharing = 0, far_pairs = 0, far_sharing = 0;
  for (image_t i = 1; i <= 144; ++i) {
    for (image_t j = i + 1; j <= 144; ++j) {
      const double d = (large.GetImage(i).ProjectionCenter() - large.GetImage(j).ProjectionCenter()).head<2>().norm();
      const bool sharing = shared.count({i, j}) > 0 && shared[{i, j}] >= 15;
      if (d < 2.5) {
        ++near_pairs;
        near_sharing += sharing;
      } else if (d > 9.0) {
        ++far_pairs;
        far_sharing += sharing;
      }
    }
  }
  EXPECT_GT(far_pairs, 300);
  EXPECT_EQ(near_sharing, near_pairs);
  EXPECT_LT(far_sharing, far_pairs / 4) << far_sharing << " of " << far_pairs;
  // Names widen with the count.
  options.num_views = 1001;
  options.num_points = 0;
  EXPECT_EQ(SynthesizeSceneLayout(options).ground_truth.GetImage(1001).name, "view_1000.png");
  EXPECT_EQ(SynthesizeSceneLayout(options).ground_truth.GetImage(1).name, "view_0000.png");
}

TEST(SyntheticScene, IsDeterministicPerSeed) {
  SyntheticSceneOptions options = TinyOptions();
  options.num_views = 2;
  const SyntheticScene a = SynthesizeScene(options);
  const SyntheticScene b = SynthesizeScene(options);
  EXPECT_EQ(a.views[1].rgb, b.views[1].rgb);
  options.seed = 3;
  const SyntheticScene c = SynthesizeScene(options);
  EXPECT_NE(a.views[1].rgb, c.views[1].rgb);
}

}  // namespace
}  // namespace salientgs
