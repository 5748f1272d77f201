#include "colmap_ext/io/camera_models.h"

#include <gtest/gtest.h>

#include <cmath>

#include "colmap_ext/io/camera.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

TEST(CameraModels, TableMatchesColmap38) {
  const auto& models = AllCameraModels();
  ASSERT_EQ(models.size(), 11u);
  const std::vector<std::pair<std::string, int>> expected = {
      {"SIMPLE_PINHOLE", 3}, {"PINHOLE", 4},        {"SIMPLE_RADIAL", 4},         {"RADIAL", 5},
      {"OPENCV", 8},         {"OPENCV_FISHEYE", 8}, {"FULL_OPENCV", 12},          {"FOV", 5},
      {"SIMPLE_RADIAL_FISHEYE", 4}, {"RADIAL_FISHEYE", 5}, {"THIN_PRISM_FISHEYE", 12}};
  for (int id = 0; id < 11; ++id) {
    const CameraModelInfo& info = models[id];
    EXPECT_EQ(static_cast<int>(info.id), id);
    EXPECT_EQ(info.name, expected[id].first);
    EXPECT_EQ(info.num_params, expected[id].second);
    EXPECT_EQ(CameraModelIdFromName(info.name), info.id);
    EXPECT_EQ(CameraModelNumParams(info.id), info.num_params);
    // Every parameter is exactly one of focal / principal point / extra.
    EXPECT_EQ(info.focal_idxs.size() + info.principal_point_idxs.size() + info.extra_params_idxs.size(),
              static_cast<size_t>(info.num_params))
        << info.name;
    const size_t commas = std::count(info.params_info.begin(), info.params_info.end(), ',');
    EXPECT_EQ(commas + 1, static_cast<size_t>(info.num_params)) << info.params_info;
    EXPECT_TRUE(ExistsCameraModelWithId(id));
  }
  EXPECT_EQ(models[10].params_info, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1");
  EXPECT_EQ(models[6].params_info, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6");
  EXPECT_FALSE(ExistsCameraModelWithId(-1));
  EXPECT_FALSE(ExistsCameraModelWithId(11));
  EXPECT_FALSE(ExistsCameraModelWithId(12));  // SIMPLE_DIVISION is COLMAP 4.0+
  EXPECT_THROW(CameraModelIdFromName("SIMPLE_DIVISION"), Error);
  EXPECT_THROW(GetCameraModelInfo(static_cast<CameraModelId>(12)), Error);
}

TEST(CameraModels, DefaultParamsAsColmap) {
  const Camera c = Camera::Create(1, CameraModelId::kSimpleRadial, 1228.8, 1024, 769);
  EXPECT_EQ(c.params, (std::vector<double>{1228.8, 512, 384.5, 0}));
  const Camera fov = Camera::Create(1, CameraModelId::kFOV, 100, 10, 20);
  EXPECT_EQ(fov.params, (std::vector<double>{100, 100, 5, 10, 0.01}));
  const Camera pin = Camera::Create(3, CameraModelId::kPinhole, 7, 8, 6);
  EXPECT_DOUBLE_EQ(pin.FocalLengthY(), 7);
  EXPECT_DOUBLE_EQ(pin.PrincipalPointY(), 3);
  EXPECT_TRUE(pin.IsPinhole());
  EXPECT_FALSE(c.IsPinhole());
}

// Hand-computed values of the distortion formulas (colmap_interface.md 5.6).
TEST(CameraModels, KnownProjections) {
  const Eigen::Vector2d uv(0.1, -0.2);
  const double r2 = 0.05;
  {
    const std::vector<double> p = {500, 320, 240, 0.1};
    const Eigen::Vector2d xy = CameraModelImgFromCam(CameraModelId::kSimpleRadial, p, uv);
    EXPECT_NEAR(xy(0), 500 * 0.1 * (1 + 0.1 * r2) + 320, 1e-12);
    EXPECT_NEAR(xy(1), 500 * -0.2 * (1 + 0.1 * r2) + 240, 1e-12);
  }
  {
    const double k1 = 0.1, k2 = -0.05, p1 = 0.01, p2 = -0.02;
    const std::vector<double> p = {500, 510, 320, 240, k1, k2, p1, p2};
    const Eigen::Vector2d xy = CameraModelImgFromCam(CameraModelId::kOpenCV, p, uv);
    const double u = uv(0), v = uv(1), radial = k1 * r2 + k2 * r2 * r2;
    const double du = u * radial + 2 * p1 * u * v + p2 * (r2 + 2 * u * u);
    const double dv = v * radial + 2 * p2 * u * v + p1 * (r2 + 2 * v * v);
    EXPECT_NEAR(xy(0), 500 * (u + du) + 320, 1e-12);
    EXPECT_NEAR(xy(1), 510 * (v + dv) + 240, 1e-12);
  }
  {
    const double k = 0.2;
    const std::vector<double> p = {500, 320, 240, k};
    const Eigen::Vector2d xy = CameraModelImgFromCam(CameraModelId::kSimpleRadialFisheye, p, uv);
    const double r = std::sqrt(r2), theta = std::atan(r), thetad = theta * (1 + k * theta * theta);
    EXPECT_NEAR(xy(0), 500 * uv(0) * thetad / r + 320, 1e-12);
    EXPECT_NEAR(xy(1), 500 * uv(1) * thetad / r + 240, 1e-12);
  }
  {
    const double omega = 0.9;
    const std::vector<double> p = {500, 500, 320, 240, omega};
    const Eigen::Vector2d xy = CameraModelImgFromCam(CameraModelId::kFOV, p, uv);
    const double r = std::sqrt(r2), factor = std::atan(2 * r * std::tan(omega / 2)) / (r * omega);
    EXPECT_NEAR(xy(0), 500 * uv(0) * factor + 320, 1e-12);
    EXPECT_NEAR(xy(1), 500 * uv(1) * factor + 240, 1e-12);
  }
  {
    // Thin prism: equidistant mapping then radial + tangential + prism terms.
    const std::vector<double> p = {500, 500, 320, 240, 0, 0, 0, 0, 0, 0, 0.01, -0.02};
    const Eigen::Vector2d xy = CameraModelImgFromCam(CameraModelId::kThinPrismFisheye, p, uv);
    const double r = std::sqrt(r2), theta = std::atan(r);
    const double uu = theta * uv(0) / r, vv = theta * uv(1) / r, rr2 = uu * uu + vv * vv;
    EXPECT_NEAR(xy(0), 500 * (uu + 0.01 * rr2) + 320, 1e-12);
    EXPECT_NEAR(xy(1), 500 * (vv - 0.02 * rr2) + 240, 1e-12);
  }
  // The principal point maps to the optical axis for every model.
  for (const CameraModelInfo& info : AllCameraModels()) {
    const Camera c = Camera::Create(1, info.id, 300, 640, 480);
    EXPECT_NEAR((c.ImgFromCam(Eigen::Vector2d::Zero()) - Eigen::Vector2d(320, 240)).norm(), 0, 1e-12)
        << info.name;
  }
}

// Project -> unproject -> project for every model with realistic distortion.
TEST(CameraModels, RoundTripEveryModel) {
  for (const CameraModelInfo& info : AllCameraModels()) {
    Camera camera = Camera::Create(1, info.id, 600, 800, 600);
    const std::vector<double> extras = {-0.08, 0.02, 0.001, -0.002, 0.003, 0.001, 0.0005, -0.0004};
    for (size_t k = 0; k < info.extra_params_idxs.size(); ++k) {
      camera.params[info.extra_params_idxs[k]] = extras[k];
    }
    if (info.id == CameraModelId::kFOV) camera.params[4] = 0.8;
    if (info.focal_idxs.size() == 2) camera.params[info.focal_idxs[1]] = 610;
    camera.Verify();
    for (double u = -0.6; u <= 0.6; u += 0.15) {
      for (double v = -0.45; v <= 0.45; v += 0.15) {
        const Eigen::Vector2d uv(u, v);
        const Eigen::Vector2d xy = camera.ImgFromCam(uv);
        const Eigen::Vector2d uv2 = camera.CamFromImg(xy);
        EXPECT_NEAR((uv2 - uv).norm(), 0, 1e-8) << info.name << " at " << u << "," << v;
        EXPECT_NEAR((camera.ImgFromCam(uv2) - xy).norm(), 0, 1e-6) << info.name;
      }
    }
    // Pixel -> ray -> pixel from the image side as well.
    for (double x = 50; x < 800; x += 175) {
      for (double y = 40; y < 600; y += 130) {
        const Eigen::Vector2d xy(x, y);
        EXPECT_NEAR((camera.ImgFromCam(camera.CamFromImg(xy)) - xy).norm(), 0, 1e-6)
            << info.name << " at pixel " << x << "," << y;
      }
    }
  }
}

TEST(CameraModels, FovTaylorBranchesAreContinuous) {
  // omega^2 < 1e-4 and r^2 < 1e-4 use COLMAP's series; they must agree with the closed form.
  const std::vector<double> small_omega = {500, 500, 0, 0, 0.0099};
  const std::vector<double> big_omega = {500, 500, 0, 0, 0.0101};
  const Eigen::Vector2d uv(0.3, 0.2);
  EXPECT_NEAR((CameraModelImgFromCam(CameraModelId::kFOV, small_omega, uv) -
               CameraModelImgFromCam(CameraModelId::kFOV, big_omega, uv)).norm(), 0, 0.01);
  const std::vector<double> p = {500, 500, 0, 0, 0.8};
  EXPECT_NEAR((CameraModelImgFromCam(CameraModelId::kFOV, p, Eigen::Vector2d(0.00999, 0)) -
               CameraModelImgFromCam(CameraModelId::kFOV, p, Eigen::Vector2d(0.01001, 0))).norm(), 0, 0.02);
}

TEST(CameraModels, WrongParamCountThrows) {
  EXPECT_THROW(CameraModelImgFromCam(CameraModelId::kOpenCV, {1, 2, 3}, Eigen::Vector2d::Zero()), Error);
  EXPECT_THROW(CameraModelCamFromImg(CameraModelId::kRadial, {1, 2, 3, 4}, Eigen::Vector2d::Zero()), Error);
  Camera c = Camera::Create(1, CameraModelId::kSimplePinhole, 100, 10, 10);
  c.params.push_back(1);
  EXPECT_THROW(c.Verify(), Error);
  c = Camera::Create(1, CameraModelId::kSimplePinhole, 100, 10, 10);
  c.params[0] = std::nan("");
  EXPECT_THROW(c.Verify(), Error);
  c = Camera::Create(1, CameraModelId::kSimplePinhole, 100, 0, 10);
  EXPECT_THROW(c.Verify(), Error);
  c.model_id = static_cast<CameraModelId>(12);
  EXPECT_THROW(c.Verify(), Error);
}

TEST(Camera, ProjectPointAndCalibration) {
  const Camera c = Camera::Create(1, CameraModelId::kPinhole, 100, 200, 100);
  EXPECT_FALSE(c.ProjectPoint(Eigen::Vector3d(0, 0, -1)).has_value());
  EXPECT_FALSE(c.ProjectPoint(Eigen::Vector3d(0, 0, 0)).has_value());
  const auto xy = c.ProjectPoint(Eigen::Vector3d(1, 2, 4));
  ASSERT_TRUE(xy.has_value());
  EXPECT_DOUBLE_EQ((*xy)(0), 100 * 0.25 + 100);
  EXPECT_DOUBLE_EQ((*xy)(1), 100 * 0.5 + 50);
  const Eigen::Matrix3d K = c.CalibrationMatrix();
  EXPECT_EQ(K(0, 0), 100);
  EXPECT_EQ(K(0, 2), 100);
  EXPECT_EQ(K(1, 2), 50);
  EXPECT_EQ(c.ModelName(), "PINHOLE");
  EXPECT_DOUBLE_EQ(c.MeanFocalLength(), 100);
}

}  // namespace
}  // namespace salientgs
