// The eleven camera models of COLMAP 3.8 (ids 0-10), their parameter orders
// and their distortion functions. This is the product's only camera model code.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace salientgs {

enum class CameraModelId : int {
  kInvalid = -1,
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCV = 4,
  kOpenCVFisheye = 5,
  kFullOpenCV = 6,
  kFOV = 7,
  kSimpleRadialFisheye = 8,
  kRadialFisheye = 9,
  kThinPrismFisheye = 10,
};

struct CameraModelInfo {
  CameraModelId id;
  std::string name;         // as in cameras.txt, e.g. "SIMPLE_RADIAL"
  int num_params;
  std::string params_info;  // e.g. "f, cx, cy, k"
  std::vector<int> focal_idxs;
  std::vector<int> principal_point_idxs;
  std::vector<int> extra_params_idxs;
};

bool ExistsCameraModelWithId(int model_id);
// Throws salientgs::Error for an unknown id / name.
const CameraModelInfo& GetCameraModelInfo(CameraModelId model_id);
CameraModelId CameraModelIdFromName(const std::string& name);
const std::string& CameraModelName(CameraModelId model_id);
int CameraModelNumParams(CameraModelId model_id);
const std::vector<CameraModelInfo>& AllCameraModels();

// Normalised camera coordinates (u, v) = (X/Z, Y/Z) -> pixel (0.5-centred), with distortion.
Eigen::Vector2d CameraModelImgFromCam(CameraModelId model_id, const std::vector<double>& params,
                                      const Eigen::Vector2d& uv);
// Pixel -> normalised coordinates; the distortion is inverted iteratively.
Eigen::Vector2d CameraModelCamFromImg(CameraModelId model_id, const std::vector<double>& params,
                                      const Eigen::Vector2d& xy);

}  // namespace salientgs
