// A camera (intrinsics) as in COLMAP 3.8: model, size, parameters and whether
// the focal length is a trusted prior. Used by every part of the product.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/io/camera_models.h"
#include "colmap_ext/io/types.h"

namespace salientgs {

struct Camera {
  camera_t camera_id = 0;
  CameraModelId model_id = CameraModelId::kInvalid;
  uint64_t width = 0;
  uint64_t height = 0;
  std::vector<double> params;  // in the model's order (camera_models.h)
  bool has_prior_focal_length = false;

  // A camera with COLMAP's default parameters: the given focal, principal point
  // at the image centre, extra parameters 0 (FOV: omega 0.01).
  static Camera Create(camera_t camera_id, CameraModelId model_id, double focal_length,
                       uint64_t width, uint64_t height);

  const std::string& ModelName() const;
  double MeanFocalLength() const;
  double FocalLengthX() const;
  double FocalLengthY() const;
  double PrincipalPointX() const;
  double PrincipalPointY() const;
  // K of the pinhole part (distortion ignored).
  Eigen::Matrix3d CalibrationMatrix() const;
  // True for SIMPLE_PINHOLE and PINHOLE (no distortion parameters).
  bool IsPinhole() const;

  // Normalised (u, v) -> pixel, distortion included.
  Eigen::Vector2d ImgFromCam(const Eigen::Vector2d& uv) const;
  // Pixel -> normalised (u, v), distortion inverted.
  Eigen::Vector2d CamFromImg(const Eigen::Vector2d& xy) const;
  // Point in camera coordinates -> pixel; nullopt when behind the camera (z <= 1e-12).
  std::optional<Eigen::Vector2d> ProjectPoint(const Eigen::Vector3d& point_in_cam) const;

  // Throws salientgs::Error when the model id is unknown, the parameter count
  // is wrong, the size is zero or a parameter is not finite.
  void Verify() const;
};

}  // namespace salientgs
