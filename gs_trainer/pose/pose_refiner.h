// Joint pose refinement of gs_train (paper section 3.4): one SE(3) pose per
// view, updated on the left in the tangent space by Adam from the view-matrix
// gradient of each step (photometric + the BA term of the backend). Per view,
// every view has its own moments and step count and moves only when it is
// trained; shared, one optimiser holds all poses as one dense parameter (the
// released reference: every step decays every view's moments, so a view keeps
// moving with its momentum between its own gradients). One view can be held
// fixed to pin the gauge. Also used for the fit of held-out poses against
// frozen Gaussians.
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
  bool shared = false;           // one dense optimiser over all views (see above)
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
  bool Moved(int view) const;
  // One Adam step with dL/d(viewmat) of `view` (row-major 4x4, the backend's
  // ReadViewMatrixGradient; every other view's gradient is 0); lr_scale
  // multiplies both learning rates (schedule). Per view, only `view` steps (the
  // fixed view never does); shared, every view but the fixed one. Returns the
  // views whose pose changed.
  std::vector<int> Step(int view, const std::array<float, 16>& v_viewmat, double lr_scale);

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
