// Joint refinement of the pinhole intrinsics during gs_train (with the poses;
// --GsTrain.intrinsics_opt): one focal scale and one principal point per
// COLMAP camera, shared by every view of that camera, each updated by its own
// Adam from the intrinsics gradient of the training step (photometric + BA
// term). Why: a first-order model fixes the principal point at the image
// centre, and the poses then absorb that error; a pose-only refinement cannot
// undo it.
//   fx = fx0 exp(s), fy = fy0 exp(s), cx = cx0 + dx, cy = cy0 + dy.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gs_trainer/optim/small_adam.h"
#include "gs_trainer/scene/pinhole_intrinsics.h"

namespace salientgs {

struct IntrinsicsRefinerOptions {
  double focal_lr = 2e-5;            // log focal length per step at lr_scale 1 (fx, fy scale together)
  double principal_point_lr = 5e-3;  // pixels (training resolution) per step at lr_scale 1
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-12;
  bool Check() const;
};

class IntrinsicsRefiner {
 public:
  // camera_of_view[v]: index into `initial` of view v's camera.
  IntrinsicsRefiner(std::vector<int> camera_of_view, std::vector<PinholeIntrinsics> initial,
                    const IntrinsicsRefinerOptions& options);

  int NumCameras() const { return static_cast<int>(initial_.size()); }
  int NumViews() const { return static_cast<int>(camera_of_view_.size()); }
  int CameraOfView(int view) const;
  PinholeIntrinsics Intrinsics(int camera) const;
  const PinholeIntrinsics& InitialIntrinsics(int camera) const;
  // One Adam step of the camera of `view` along dL/d(fx, fy, cx, cy) (the
  // backend's CameraGradient::intrinsics). Returns whether it changed.
  bool Step(int view, const std::array<float, 4>& v_intrinsics, double lr_scale);

  // Corrections, moments and step counts as a flat vector (checkpoints).
  std::vector<double> State() const;
  // Throws salientgs::Error when `state` was written for another number of cameras.
  void RestoreState(const std::vector<double>& state);

 private:
  IntrinsicsRefinerOptions options_;
  std::vector<int> camera_of_view_;
  std::vector<PinholeIntrinsics> initial_;
  std::vector<Eigen::Vector3d> theta_;  // (s, dx, dy) per camera
  std::vector<SmallAdamState<3>> adam_;
};

}  // namespace salientgs
