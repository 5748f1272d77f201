// Scene loading pieces: downscale with intrinsics, alpha compositing, the
// name-sorted hold-out split, the extent, k-NN init scales, option checks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "colmap_ext/util/logging.h"
#include "gs_trainer/render/cpu/sh.h"
#include "gs_trainer/scene/gaussian_init.h"
#include "gs_trainer/scene/training_scene.h"
#include "gs_trainer/train/gs_train_options.h"

namespace salientgs {
namespace {

Camera PinholeCamera(int w, int h) {
  Camera c;
  c.camera_id = 1;
  c.model_id = CameraModelId::kPinhole;
  c.width = w;
  c.height = h;
  c.params = {100, 110, w / 2.0 + 0.3, h / 2.0 - 0.2};
  return c;
}

TEST(TrainingScene, DownscaleAveragesPixelsAndScalesIntrinsics) {
  const Camera cam = PinholeCamera(64, 32);
  Image image;
  image.image_id = 1;
  image.name = "a.png";
  Bitmap bmp;
  bmp.width = 64;
  bmp.height = 32;
  bmp.channels = 3;
  bmp.data.resize(64 * 32 * 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) bmp.At(x, y, c) = static_cast<uint8_t>((x % 2) * 200 + c);
  SceneLoadOptions options;
  options.downscale = 2;
  const TrainingView v = MakeTrainingView(cam, image, bmp, options);
  EXPECT_EQ(v.camera.width, 32);
  EXPECT_EQ(v.camera.height, 16);
  EXPECT_FLOAT_EQ(v.camera.fx, 50.f);
  EXPECT_FLOAT_EQ(v.camera.fy, 55.f);
  EXPECT_FLOAT_EQ(v.camera.cx, (32.3f) / 2);
  EXPECT_FLOAT_EQ(v.camera.cy, (15.8f) / 2);
  EXPECT_NEAR(v.rgb[0], 100.f / 255.f, 1e-6);  // mean of 0 and 200
  EXPECT_NEAR(v.rgb[2], 102.f / 255.f, 1e-6);
}

TEST(TrainingScene, AlphaIsCompositedOnTheBackground) {
  const Camera cam = PinholeCamera(16, 16);
  Image image;
  image.name = "rgba.png";
  Bitmap bmp;
  bmp.width = bmp.height = 16;
  bmp.channels = 4;
  bmp.data.assign(16 * 16 * 4, 0);
  for (int i = 0; i < 16 * 16; ++i) {
    bmp.data[i * 4] = 255;      // red
    bmp.data[i * 4 + 3] = 51;   // alpha 0.2
  }
  SceneLoadOptions options;
  options.background = {0.f, 1.f, 1.f};
  const TrainingView v = MakeTrainingView(cam, image, bmp, options);
  EXPECT_NEAR(v.rgb[0], 0.2f, 1e-6);
  EXPECT_NEAR(v.rgb[1], 0.8f, 1e-6);
  EXPECT_NEAR(v.rgb[2], 0.8f, 1e-6);
}

TEST(TrainingScene, WrongSizeAndDistortedCamerasAreRejected) {
  Camera cam = PinholeCamera(32, 16);
  Image image;
  image.name = "x.png";
  Bitmap bmp;
  bmp.width = 30;
  bmp.height = 16;
  bmp.channels = 3;
  bmp.data.resize(30 * 16 * 3);
  EXPECT_THROW(MakeTrainingView(cam, image, bmp, SceneLoadOptions()), Error);
  cam.model_id = CameraModelId::kOpenCV;
  cam.params = {100, 100, 16, 8, 0.1, 0, 0, 0};
  try {
    MakeRenderCamera(cam, Rigid3d(), 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("image_undistorter"), std::string::npos);
  }
}

TEST(TrainingScene, HoldsOutEveryEighthBySortedNameAndComputesTheExtent) {
  Reconstruction rec;
  rec.AddCamera(PinholeCamera(16, 16));
  std::vector<TrainingView> views;
  for (int i = 0; i < 17; ++i) {
    Image image;
    image.image_id = i + 1;
    image.camera_id = 1;
    char name[16];
    std::snprintf(name, sizeof(name), "img_%02d.png", 16 - i);  // reverse order on purpose
    image.name = name;
    image.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-i, 0, 0));
    rec.AddImage(image);
    TrainingView v;
    v.image_id = image.image_id;
    v.name = image.name;
    views.push_back(v);
  }
  SceneLoadOptions options;
  options.eval = true;
  const TrainingScene scene = AssembleTrainingScene(rec, views, options);
  ASSERT_EQ(scene.test.size(), 3u);
  EXPECT_EQ(scene.test[0].name, "img_00.png");
  EXPECT_EQ(scene.test[1].name, "img_08.png");
  EXPECT_EQ(scene.test[2].name, "img_16.png");
  EXPECT_EQ(scene.train.size(), 14u);
  // Training centres x = 16 - k for the 14 training names: extent = 1.1 * max |c - mean|.
  double mean = 0, max_dist = 0;
  std::vector<double> xs;
  for (const TrainingView& v : scene.train) xs.push_back(rec.GetImage(v.image_id).ProjectionCenter().x());
  for (double x : xs) mean += x / xs.size();
  for (double x : xs) max_dist = std::max(max_dist, std::abs(x - mean));
  EXPECT_NEAR(scene.extent, 1.1 * max_dist, 1e-9);
}

TEST(GaussianInit, KnnMatchesBruteForceAndSetsMcmcDefaults) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> pts(500);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng));
  pts[7] = pts[3];  // a duplicate
  const std::vector<double> d2 = MeanSquaredKnnDistances(pts, 3);
  for (size_t i = 0; i < pts.size(); ++i) {
    std::vector<double> all;
    for (size_t j = 0; j < pts.size(); ++j)
      if (j != i) all.push_back((pts[i] - pts[j]).squaredNorm());
    std::sort(all.begin(), all.end());
    EXPECT_NEAR(d2[i], std::max(1e-7, (all[0] + all[1] + all[2]) / 3), 1e-12) << i;
  }
  std::vector<Eigen::Vector3f> colors(pts.size(), Eigen::Vector3f(1.f, 0.5f, 0.f));
  const GaussianParams g = GaussiansFromPoints(pts, colors, GaussianInitOptions());
  ASSERT_EQ(g.Size(), 500u);
  EXPECT_NEAR(g.log_scales[0], std::log(0.1 * std::sqrt(d2[0])), 1e-5);
  EXPECT_EQ(g.log_scales[0], g.log_scales[2]);  // isotropic
  EXPECT_EQ(g.opacity_logits[0], 0.f);          // sigmoid(0) = 0.5
  EXPECT_EQ(g.quats[0], 1.f);
  EXPECT_NEAR(0.5 + cpu::kShC0 * g.sh[0], 1.0, 1e-6);
  EXPECT_NEAR(0.5 + cpu::kShC0 * g.sh[2], 0.0, 1e-6);
  EXPECT_EQ(g.sh[3], 0.f);  // rest bands start at zero
}

TEST(GsTrainOptions, CheckRejectsBadValues) {
  GsTrainOptions o;
  EXPECT_TRUE(o.Check());
  o.downscale = 3;
  EXPECT_FALSE(o.Check());
  o = GsTrainOptions();
  o.background = "0.1,0.2";
  EXPECT_FALSE(o.Check());
  o.background = "0.1,0.2,0.3";
  EXPECT_TRUE(o.Check());
  EXPECT_FLOAT_EQ(o.BackgroundColor()[2], 0.3f);
  o.sh_degree = 4;
  EXPECT_FALSE(o.Check());
  o = GsTrainOptions();
  o.init_opacity = 1.0;
  EXPECT_FALSE(o.Check());
  o = GsTrainOptions();
  o.device = static_cast<BackendDevice>(5);  // no name: only a cast makes one
  EXPECT_FALSE(o.Check());
}

}  // namespace
}  // namespace salientgs
