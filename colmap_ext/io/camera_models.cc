#include "colmap_ext/io/camera_models.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// The model table of COLMAP 3.8 (src/base/camera_models.h), in id order.
std::vector<CameraModelInfo> MakeModelTable() {
  using Id = CameraModelId;
  return {
      {Id::kSimplePinhole, "SIMPLE_PINHOLE", 3, "f, cx, cy", {0}, {1, 2}, {}},
      {Id::kPinhole, "PINHOLE", 4, "fx, fy, cx, cy", {0, 1}, {2, 3}, {}},
      {Id::kSimpleRadial, "SIMPLE_RADIAL", 4, "f, cx, cy, k", {0}, {1, 2}, {3}},
      {Id::kRadial, "RADIAL", 5, "f, cx, cy, k1, k2", {0}, {1, 2}, {3, 4}},
      {Id::kOpenCV, "OPENCV", 8, "fx, fy, cx, cy, k1, k2, p1, p2", {0, 1}, {2, 3}, {4, 5, 6, 7}},
      {Id::kOpenCVFisheye, "OPENCV_FISHEYE", 8, "fx, fy, cx, cy, k1, k2, k3, k4", {0, 1}, {2, 3},
       {4, 5, 6, 7}},
      {Id::kFullOpenCV, "FULL_OPENCV", 12, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6",
       {0, 1}, {2, 3}, {4, 5, 6, 7, 8, 9, 10, 11}},
      {Id::kFOV, "FOV", 5, "fx, fy, cx, cy, omega", {0, 1}, {2, 3}, {4}},
      {Id::kSimpleRadialFisheye, "SIMPLE_RADIAL_FISHEYE", 4, "f, cx, cy, k", {0}, {1, 2}, {3}},
      {Id::kRadialFisheye, "RADIAL_FISHEYE", 5, "f, cx, cy, k1, k2", {0}, {1, 2}, {3, 4}},
      {Id::kThinPrismFisheye, "THIN_PRISM_FISHEYE", 12,
       "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1", {0, 1}, {2, 3},
       {4, 5, 6, 7, 8, 9, 10, 11}},
  };
}

// Offset (u, v) -> (du, dv) of the models whose distortion is additive in
// normalised coordinates (all but the pinholes and FOV). `k` points to the
// extra parameters. Equations as COLMAP 3.8's `Distortion` functions.
Eigen::Vector2d AdditiveDistortion(CameraModelId id, const double* k, double u, double v) {
  const double u2 = u * u, v2 = v * v, uv = u * v, r2 = u2 + v2;
  switch (id) {
    case CameraModelId::kSimpleRadial: {
      const double radial = k[0] * r2;
      return {u * radial, v * radial};
    }
    case CameraModelId::kRadial: {
      const double radial = k[0] * r2 + k[1] * r2 * r2;
      return {u * radial, v * radial};
    }
    case CameraModelId::kOpenCV: {
      const double radial = k[0] * r2 + k[1] * r2 * r2;
      return {u * radial + 2 * k[2] * uv + k[3] * (r2 + 2 * u2),
              v * radial + 2 * k[3] * uv + k[2] * (r2 + 2 * v2)};
    }
    case CameraModelId::kFullOpenCV: {
      const double r4 = r2 * r2, r6 = r4 * r2;
      // k1, k2, p1, p2, k3, k4, k5, k6
      const double radial = (1 + k[0] * r2 + k[1] * r4 + k[4] * r6) /
                            (1 + k[5] * r2 + k[6] * r4 + k[7] * r6);
      return {u * radial + 2 * k[2] * uv + k[3] * (r2 + 2 * u2) - u,
              v * radial + 2 * k[3] * uv + k[2] * (r2 + 2 * v2) - v};
    }
    case CameraModelId::kOpenCVFisheye:
    case CameraModelId::kSimpleRadialFisheye:
    case CameraModelId::kRadialFisheye: {
      // Equidistant fisheye: the radius becomes theta_d = theta * poly(theta^2).
      const double r = std::sqrt(r2);
      if (!(r > kEps)) return {0, 0};
      const double theta = std::atan(r);
      const double t2 = theta * theta, t4 = t2 * t2;
      double poly = 1;
      if (id == CameraModelId::kSimpleRadialFisheye) {
        poly += k[0] * t2;
      } else if (id == CameraModelId::kRadialFisheye) {
        poly += k[0] * t2 + k[1] * t4;
      } else {
        poly += k[0] * t2 + k[1] * t4 + k[2] * t4 * t2 + k[3] * t4 * t4;
      }
      const double thetad = theta * poly;
      return {u * thetad / r - u, v * thetad / r - v};
    }
    case CameraModelId::kThinPrismFisheye: {
      // Applied to the already fisheye-mapped coordinates (see ImgFromCam).
      // k1, k2, p1, p2, k3, k4, sx1, sy1
      const double r4 = r2 * r2, r6 = r4 * r2, r8 = r6 * r2;
      const double radial = k[0] * r2 + k[1] * r4 + k[4] * r6 + k[5] * r8;
      return {u * radial + 2 * k[2] * uv + k[3] * (r2 + 2 * u2) + k[6] * r2,
              v * radial + 2 * k[3] * uv + k[2] * (r2 + 2 * v2) + k[7] * r2};
    }
    default:
      return {0, 0};
  }
}

// Newton iteration with central-difference Jacobians, as COLMAP 3.8's
// BaseCameraModel::IterativeUndistortion (100 iterations, step norm^2 < 1e-10).
Eigen::Vector2d IterativeUndistortion(CameraModelId id, const double* k, const Eigen::Vector2d& x0) {
  constexpr int kNumIterations = 100;
  constexpr double kMaxStepNorm = 1e-10;
  constexpr double kRelStepSize = 1e-6;
  Eigen::Vector2d x = x0;
  for (int i = 0; i < kNumIterations; ++i) {
    const double step0 = std::max(kEps, std::abs(kRelStepSize * x(0)));
    const double step1 = std::max(kEps, std::abs(kRelStepSize * x(1)));
    const Eigen::Vector2d d = AdditiveDistortion(id, k, x(0), x(1));
    const Eigen::Vector2d d0b = AdditiveDistortion(id, k, x(0) - step0, x(1));
    const Eigen::Vector2d d0f = AdditiveDistortion(id, k, x(0) + step0, x(1));
    const Eigen::Vector2d d1b = AdditiveDistortion(id, k, x(0), x(1) - step1);
    const Eigen::Vector2d d1f = AdditiveDistortion(id, k, x(0), x(1) + step1);
    Eigen::Matrix2d J;
    J(0, 0) = 1 + (d0f(0) - d0b(0)) / (2 * step0);
    J(0, 1) = (d1f(0) - d1b(0)) / (2 * step1);
    J(1, 0) = (d0f(1) - d0b(1)) / (2 * step0);
    J(1, 1) = 1 + (d1f(1) - d1b(1)) / (2 * step1);
    const Eigen::Vector2d step = J.inverse() * (x + d - x0);
    x -= step;
    if (step.squaredNorm() < kMaxStepNorm) break;
  }
  return x;
}

// FOV model (Devernay & Faugeras): closed-form forward and inverse factors,
// with COLMAP 3.8's Taylor branches near omega = 0 and r = 0.
double FovDistortionFactor(double omega, double r2) {
  constexpr double kFovEps = 1e-4;
  const double omega2 = omega * omega;
  if (omega2 < kFovEps) return (omega2 * r2) / 3 - omega2 / 12 + 1;
  if (r2 < kFovEps) {
    const double t = std::tan(omega / 2);
    return (-2 * t * (4 * r2 * t * t - 3)) / (3 * omega);
  }
  const double r = std::sqrt(r2);
  return std::atan(r * 2 * std::tan(omega / 2)) / (r * omega);
}

double FovUndistortionFactor(double omega, double r2) {
  constexpr double kFovEps = 1e-4;
  const double omega2 = omega * omega;
  if (omega2 < kFovEps) return (omega2 * r2) / 3 - omega2 / 12 + 1;
  if (r2 < kFovEps) return (omega * (omega * omega * r2 + 3)) / (6 * std::tan(omega / 2));
  const double r = std::sqrt(r2);
  return std::tan(r * omega) / (r * 2 * std::tan(omega / 2));
}

void CheckParams(CameraModelId model_id, const std::vector<double>& params) {
  const int n = CameraModelNumParams(model_id);
  if (static_cast<int>(params.size()) != n) {
    THROW_ERROR("Camera model " << CameraModelName(model_id) << " takes " << n
                                << " parameters, got " << params.size());
  }
}

}  // namespace

const std::vector<CameraModelInfo>& AllCameraModels() {
  static const std::vector<CameraModelInfo> models = MakeModelTable();
  return models;
}

bool ExistsCameraModelWithId(int model_id) {
  return model_id >= 0 && model_id < static_cast<int>(AllCameraModels().size());
}

const CameraModelInfo& GetCameraModelInfo(CameraModelId model_id) {
  const int id = static_cast<int>(model_id);
  if (!ExistsCameraModelWithId(id)) {
    THROW_ERROR("Unknown camera model id " << id << " (COLMAP 3.8 knows ids 0-10)");
  }
  return AllCameraModels()[id];
}

CameraModelId CameraModelIdFromName(const std::string& name) {
  for (const CameraModelInfo& info : AllCameraModels()) {
    if (info.name == name) return info.id;
  }
  THROW_ERROR("Unknown camera model name '" << name << "' (COLMAP 3.8 knows SIMPLE_PINHOLE, "
              "PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE, FULL_OPENCV, FOV, "
              "SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE, THIN_PRISM_FISHEYE)");
}

const std::string& CameraModelName(CameraModelId model_id) { return GetCameraModelInfo(model_id).name; }

int CameraModelNumParams(CameraModelId model_id) { return GetCameraModelInfo(model_id).num_params; }

Eigen::Vector2d CameraModelImgFromCam(CameraModelId model_id, const std::vector<double>& params,
                                      const Eigen::Vector2d& uv) {
  CheckParams(model_id, params);
  const double* p = params.data();
  const double u = uv(0), v = uv(1);
  switch (model_id) {
    case CameraModelId::kSimplePinhole:
      return {p[0] * u + p[1], p[0] * v + p[2]};
    case CameraModelId::kPinhole:
      return {p[0] * u + p[2], p[1] * v + p[3]};
    case CameraModelId::kSimpleRadial:
    case CameraModelId::kRadial:
    case CameraModelId::kSimpleRadialFisheye:
    case CameraModelId::kRadialFisheye: {
      const Eigen::Vector2d d = AdditiveDistortion(model_id, p + 3, u, v);
      return {p[0] * (u + d(0)) + p[1], p[0] * (v + d(1)) + p[2]};
    }
    case CameraModelId::kOpenCV:
    case CameraModelId::kOpenCVFisheye:
    case CameraModelId::kFullOpenCV: {
      const Eigen::Vector2d d = AdditiveDistortion(model_id, p + 4, u, v);
      return {p[0] * (u + d(0)) + p[2], p[1] * (v + d(1)) + p[3]};
    }
    case CameraModelId::kFOV: {
      const double factor = FovDistortionFactor(p[4], u * u + v * v);
      return {p[0] * (u * factor) + p[2], p[1] * (v * factor) + p[3]};
    }
    case CameraModelId::kThinPrismFisheye: {
      // Equidistant mapping first, then the thin-prism offsets on top.
      const double r = std::sqrt(u * u + v * v);
      double uu = u, vv = v;
      if (r > kEps) {
        const double theta = std::atan(r);
        uu = theta * u / r;
        vv = theta * v / r;
      }
      const Eigen::Vector2d d = AdditiveDistortion(model_id, p + 4, uu, vv);
      return {p[0] * (uu + d(0)) + p[2], p[1] * (vv + d(1)) + p[3]};
    }
    default:
      THROW_ERROR("Unknown camera model id " << static_cast<int>(model_id));
  }
}

Eigen::Vector2d CameraModelCamFromImg(CameraModelId model_id, const std::vector<double>& params,
                                      const Eigen::Vector2d& xy) {
  CheckParams(model_id, params);
  const double* p = params.data();
  switch (model_id) {
    case CameraModelId::kSimplePinhole:
      return {(xy(0) - p[1]) / p[0], (xy(1) - p[2]) / p[0]};
    case CameraModelId::kPinhole:
      return {(xy(0) - p[2]) / p[0], (xy(1) - p[3]) / p[1]};
    case CameraModelId::kSimpleRadial:
    case CameraModelId::kRadial:
    case CameraModelId::kSimpleRadialFisheye:
    case CameraModelId::kRadialFisheye: {
      const Eigen::Vector2d uv((xy(0) - p[1]) / p[0], (xy(1) - p[2]) / p[0]);
      return IterativeUndistortion(model_id, p + 3, uv);
    }
    case CameraModelId::kOpenCV:
    case CameraModelId::kOpenCVFisheye:
    case CameraModelId::kFullOpenCV: {
      const Eigen::Vector2d uv((xy(0) - p[2]) / p[0], (xy(1) - p[3]) / p[1]);
      return IterativeUndistortion(model_id, p + 4, uv);
    }
    case CameraModelId::kFOV: {
      const double uu = (xy(0) - p[2]) / p[0], vv = (xy(1) - p[3]) / p[1];
      const double factor = FovUndistortionFactor(p[4], uu * uu + vv * vv);
      return {uu * factor, vv * factor};
    }
    case CameraModelId::kThinPrismFisheye: {
      const Eigen::Vector2d uv((xy(0) - p[2]) / p[0], (xy(1) - p[3]) / p[1]);
      Eigen::Vector2d x = IterativeUndistortion(model_id, p + 4, uv);
      // Undo the equidistant mapping: theta -> tan(theta).
      const double theta = x.norm();
      const double theta_cos_theta = theta * std::cos(theta);
      if (theta_cos_theta > kEps) x *= std::sin(theta) / theta_cos_theta;
      return x;
    }
    default:
      THROW_ERROR("Unknown camera model id " << static_cast<int>(model_id));
  }
}

}  // namespace salientgs
