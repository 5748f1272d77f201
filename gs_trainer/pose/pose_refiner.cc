#include "gs_trainer/pose/pose_refiner.h"

#include <cmath>

#include "colmap_ext/util/logging.h"

namespace salientgs {

bool PoseRefinerOptions::Check() const {
  CHECK_OPTION_GE(rotation_lr, 0.0);
  CHECK_OPTION_GE(translation_lr, 0.0);
  CHECK_OPTION_GE(fixed_view, -1);
  CHECK_OPTION_GT(beta1, 0.0);
  CHECK_OPTION_LT(beta1, 1.0);
  CHECK_OPTION_GT(beta2, 0.0);
  CHECK_OPTION_LT(beta2, 1.0);
  CHECK_OPTION_GT(eps, 0.0);
  return true;
}

PoseRefiner::PoseRefiner(std::vector<Rigid3d> initial_poses, const PoseRefinerOptions& options)
    : options_(options), initial_(std::move(initial_poses)) {
  THROW_CHECK_MSG(options_.Check(), "invalid pose refinement options");
  poses_ = initial_;
  adam_.assign(poses_.size(), SmallAdamState<6>());
}

const Rigid3d& PoseRefiner::Pose(int view) const {
  THROW_CHECK_MSG(view >= 0 && view < NumViews(), "pose index " << view);
  return poses_[view];
}

const Rigid3d& PoseRefiner::InitialPose(int view) const {
  THROW_CHECK_MSG(view >= 0 && view < NumViews(), "pose index " << view);
  return initial_[view];
}

std::vector<int> PoseRefiner::Step(int view, const std::array<float, 16>& v_viewmat, double lr_scale) {
  THROW_CHECK_MSG(view >= 0 && view < NumViews(), "pose index " << view);
  std::vector<int> moved;
  if (lr_scale <= 0) return moved;
  Vector6d g = ViewMatrixGradientToTangent(v_viewmat, poses_[view]);
  // A degenerate render (nothing visible) must not poison the pose.
  if (!g.allFinite()) {
    if (!options_.shared) return moved;
    g.setZero();
  }
  Vector6d lr;
  for (int k = 0; k < 6; ++k) lr(k) = (k < 3 ? options_.translation_lr : options_.rotation_lr) * lr_scale;
  auto step = [&](int i, const Vector6d& gi) {
    const Vector6d delta = SmallAdamStep<6>(gi, lr, options_.beta1, options_.beta2, options_.eps, &adam_[i]);
    if (delta.isZero(0)) return;
    // Compose on the left, where the gradient was taken: no drift of the tangent frame.
    poses_[i] = ExpSe3(delta) * poses_[i];
    poses_[i].rotation.normalize();
    moved.push_back(i);
  };
  if (!options_.shared) {
    if (view != options_.fixed_view) step(view, g);
    return moved;
  }
  for (int i = 0; i < NumViews(); ++i)
    if (i != options_.fixed_view) step(i, i == view ? g : Vector6d::Zero());
  return moved;
}

bool PoseRefiner::Moved(int view) const {
  const Rigid3d& a = Pose(view);
  const Rigid3d& b = initial_[view];
  return a.translation != b.translation || a.rotation.coeffs() != b.rotation.coeffs();
}

double PoseRefiner::RotationChangeDeg(int view) const {
  const Eigen::Quaterniond d = Pose(view).rotation * initial_[view].rotation.conjugate();
  return Eigen::AngleAxisd(d).angle() * 180.0 / M_PI;
}

double PoseRefiner::CenterChange(int view) const { return (Pose(view).Center() - initial_[view].Center()).norm(); }

// Layout per view: qw qx qy qz tx ty tz, m[6], v[6], steps.
std::vector<double> PoseRefiner::State() const {
  std::vector<double> s;
  s.reserve(poses_.size() * 20 + 1);
  s.push_back(static_cast<double>(poses_.size()));
  for (size_t i = 0; i < poses_.size(); ++i) {
    const Eigen::Quaterniond& q = poses_[i].rotation;
    s.insert(s.end(), {q.w(), q.x(), q.y(), q.z()});
    for (int k = 0; k < 3; ++k) s.push_back(poses_[i].translation(k));
    AppendSmallAdamState(adam_[i], &s);
  }
  return s;
}

void PoseRefiner::RestoreState(const std::vector<double>& s) {
  THROW_CHECK_MSG(!s.empty() && s[0] == static_cast<double>(poses_.size()) && s.size() == poses_.size() * 20 + 1,
                  "the checkpoint's pose state is for " << (s.empty() ? 0.0 : s[0]) << " views, this run has "
                                                        << poses_.size());
  size_t o = 1;
  for (size_t i = 0; i < poses_.size(); ++i) {
    poses_[i].rotation = Eigen::Quaterniond(s[o], s[o + 1], s[o + 2], s[o + 3]);  // stored normalised: bit-exact
    for (int k = 0; k < 3; ++k) poses_[i].translation(k) = s[o + 4 + k];
    o = ReadSmallAdamState(s, o + 7, &adam_[i]);
  }
}

}  // namespace salientgs
