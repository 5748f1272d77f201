// Joint pose refinement of gs_train (issue 6; paper section 3.4): one SE(3)
// pose per training view, updated on the left in the tangent space by its own
// Adam (per-view moments and step counts) from the view-matrix gradient of
// each training step (photometric + the BA term of the backend). One view can
// be held fixed to pin the gauge (camera 0). Also used with every view free for
// the test-time fit of held-out poses against frozen Gaussians.
#pragma once

#include <array>
#include <vector>

#include "colmap_ext/io/rigid3.h"
#include "gs_trainer/optim/small_adam.h"
#include "gs_trainer/pose/se3.h"

namespace salientgs {

struct PoseRefinerOptions {
  double rotation_lr = 5e-4;     // radians per step at lr_scale 1
  double translation_lr = 5e-4;  // world units per step at lr_scale 1 (the trainer scales by the extent)
  int fixed_view = 0;            // never moves; -1: all views free
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-12;
  bool Check() const;
};

class PoseRefiner {
 public:
  PoseRefiner(std::vector<Rigid3d> initial_poses, const PoseRefinerOptions& options);

  int NumViews() const { return static_cast<int>(poses_.size()); }
  const Rigid3d& Pose(int view) const;
  const Rigid3d& InitialPose(int view) const;
  // Whether a step has changed this view's pose yet.
  bool Moved(int view) const { return adam_.at(view).steps > 0; }
  // One Adam step of `view` along dL/d(viewmat) (row-major 4x4, the backend's
  // ReadViewMatrixGradient); lr_scale multiplies both learning rates (schedule).
  // A step of the fixed view does nothing. Returns whether the pose changed.
  bool Step(int view, const std::array<float, 16>& v_viewmat, double lr_scale);

  // Rotation angle (degrees) and centre displacement (world units) of the
  // correction applied so far to a view.
  double RotationChangeDeg(int view) const;
  double CenterChange(int view) const;

  // Poses, moments and step counts as a flat vector (checkpoints).
  std::vector<double> State() const;
  // Throws salientgs::Error when `state` was written for another number of views.
  void RestoreState(const std::vector<double>& state);

 private:
  PoseRefinerOptions options_;
  std::vector<Rigid3d> initial_, poses_;
  std::vector<SmallAdamState<6>> adam_;
};

}  // namespace salientgs
