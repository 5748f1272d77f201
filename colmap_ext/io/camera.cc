#include "colmap_ext/io/camera.h"

#include <cmath>

#include "colmap_ext/util/logging.h"

namespace salientgs {

Camera Camera::Create(camera_t camera_id, CameraModelId model_id, double focal_length,
                      uint64_t width, uint64_t height) {
  const CameraModelInfo& info = GetCameraModelInfo(model_id);
  Camera camera;
  camera.camera_id = camera_id;
  camera.model_id = model_id;
  camera.width = width;
  camera.height = height;
  camera.params.assign(info.num_params, 0.0);
  for (int idx : info.focal_idxs) camera.params[idx] = focal_length;
  camera.params[info.principal_point_idxs[0]] = width / 2.0;
  camera.params[info.principal_point_idxs[1]] = height / 2.0;
  // COLMAP 3.8 starts FOV at omega = 0.01 (zero would make the model singular).
  if (model_id == CameraModelId::kFOV) camera.params[4] = 1e-2;
  return camera;
}

const std::string& Camera::ModelName() const { return CameraModelName(model_id); }

double Camera::MeanFocalLength() const {
  const CameraModelInfo& info = GetCameraModelInfo(model_id);
  THROW_CHECK_EQ(params.size(), static_cast<size_t>(info.num_params));
  double sum = 0;
  for (int idx : info.focal_idxs) sum += params[idx];
  return sum / info.focal_idxs.size();
}

double Camera::FocalLengthX() const {
  const CameraModelInfo& info = GetCameraModelInfo(model_id);
  THROW_CHECK_EQ(params.size(), static_cast<size_t>(info.num_params));
  return params[info.focal_idxs[0]];
}

double Camera::FocalLengthY() const {
  const CameraModelInfo& info = GetCameraModelInfo(model_id);
  THROW_CHECK_EQ(params.size(), static_cast<size_t>(info.num_params));
  return params[info.focal_idxs.size() == 1 ? info.focal_idxs[0] : info.focal_idxs[1]];
}

double Camera::PrincipalPointX() const {
  const CameraModelInfo& info = GetCameraModelInfo(model_id);
  THROW_CHECK_EQ(params.size(), static_cast<size_t>(info.num_params));
  return params[info.principal_point_idxs[0]];
}

double Camera::PrincipalPointY() const {
  const CameraModelInfo& info = GetCameraModelInfo(model_id);
  THROW_CHECK_EQ(params.size(), static_cast<size_t>(info.num_params));
  return params[info.principal_point_idxs[1]];
}

Eigen::Matrix3d Camera::CalibrationMatrix() const {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = FocalLengthX();
  K(1, 1) = FocalLengthY();
  K(0, 2) = PrincipalPointX();
  K(1, 2) = PrincipalPointY();
  return K;
}

bool Camera::IsPinhole() const {
  return model_id == CameraModelId::kSimplePinhole || model_id == CameraModelId::kPinhole;
}

Eigen::Vector2d Camera::ImgFromCam(const Eigen::Vector2d& uv) const {
  return CameraModelImgFromCam(model_id, params, uv);
}

Eigen::Vector2d Camera::CamFromImg(const Eigen::Vector2d& xy) const {
  return CameraModelCamFromImg(model_id, params, xy);
}

std::optional<Eigen::Vector2d> Camera::ProjectPoint(const Eigen::Vector3d& point_in_cam) const {
  if (!(point_in_cam.z() > 1e-12)) return std::nullopt;
  return ImgFromCam(Eigen::Vector2d(point_in_cam.x() / point_in_cam.z(),
                                    point_in_cam.y() / point_in_cam.z()));
}

void Camera::Verify() const {
  const int id = static_cast<int>(model_id);
  if (!ExistsCameraModelWithId(id)) {
    THROW_ERROR("Camera " << camera_id << " has unknown camera model id " << id
                          << " (COLMAP 3.8 knows ids 0-10)");
  }
  const CameraModelInfo& info = GetCameraModelInfo(model_id);
  if (params.size() != static_cast<size_t>(info.num_params)) {
    THROW_ERROR("Camera " << camera_id << " (" << info.name << ") has " << params.size()
                          << " parameters, the model takes " << info.num_params << " ("
                          << info.params_info << ")");
  }
  if (width == 0 || height == 0) {
    THROW_ERROR("Camera " << camera_id << " has an empty image size " << width << "x" << height);
  }
  for (size_t i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params[i])) {
      THROW_ERROR("Camera " << camera_id << " has a non-finite parameter " << i << " ("
                            << params[i] << ")");
    }
  }
  for (int i : info.focal_idxs) {
    if (!(params[i] > 0)) {
      THROW_ERROR("Camera " << camera_id << " (" << info.name << ") has the focal length " << params[i]
                            << "; it must be positive");
    }
  }
}

}  // namespace salientgs
