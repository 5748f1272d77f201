#include "gs_trainer/pose/intrinsics_refiner.h"

#include <cmath>

#include "colmap_ext/util/logging.h"

namespace salientgs {

bool IntrinsicsRefinerOptions::Check() const {
  CHECK_OPTION_GE(focal_lr, 0.0);
  CHECK_OPTION_GE(principal_point_lr, 0.0);
  CHECK_OPTION_GT(beta1, 0.0);
  CHECK_OPTION_LT(beta1, 1.0);
  CHECK_OPTION_GT(beta2, 0.0);
  CHECK_OPTION_LT(beta2, 1.0);
  CHECK_OPTION_GT(eps, 0.0);
  return true;
}

IntrinsicsRefiner::IntrinsicsRefiner(std::vector<int> camera_of_view, std::vector<PinholeIntrinsics> initial,
                                     const IntrinsicsRefinerOptions& options)
    : options_(options), camera_of_view_(std::move(camera_of_view)), initial_(std::move(initial)) {
  THROW_CHECK_MSG(options_.Check(), "invalid intrinsics refinement options");
  for (int c : camera_of_view_) THROW_CHECK_MSG(c >= 0 && c < NumCameras(), "camera index " << c);
  for (const PinholeIntrinsics& k : initial_) THROW_CHECK_MSG(k.fx > 0 && k.fy > 0, "focal lengths must be positive");
  theta_.assign(initial_.size(), Eigen::Vector3d::Zero());
  adam_.assign(initial_.size(), SmallAdamState<3>());
}

int IntrinsicsRefiner::CameraOfView(int view) const {
  THROW_CHECK_MSG(view >= 0 && view < NumViews(), "view index " << view);
  return camera_of_view_[view];
}

const PinholeIntrinsics& IntrinsicsRefiner::InitialIntrinsics(int camera) const {
  THROW_CHECK_MSG(camera >= 0 && camera < NumCameras(), "camera index " << camera);
  return initial_[camera];
}

PinholeIntrinsics IntrinsicsRefiner::Intrinsics(int camera) const {
  PinholeIntrinsics k = InitialIntrinsics(camera);
  const Eigen::Vector3d& t = theta_[camera];
  k.fx *= std::exp(t(0));
  k.fy *= std::exp(t(0));
  k.cx += t(1);
  k.cy += t(2);
  return k;
}

bool IntrinsicsRefiner::Step(int view, const std::array<float, 4>& g, double lr_scale) {
  const int c = CameraOfView(view);
  if (lr_scale <= 0) return false;
  const PinholeIntrinsics k = Intrinsics(c);
  // d/ds of fx = fx0 e^s, fy = fy0 e^s.
  const Eigen::Vector3d grad(g[0] * k.fx + g[1] * k.fy, g[2], g[3]);
  if (!grad.allFinite()) return false;  // a degenerate render must not poison the camera
  const Eigen::Vector3d lr =
      lr_scale * Eigen::Vector3d(options_.focal_lr, options_.principal_point_lr, options_.principal_point_lr);
  theta_[c] += SmallAdamStep<3>(grad, lr, options_.beta1, options_.beta2, options_.eps, &adam_[c]);
  return true;
}

// Layout per camera: theta[3], m[3], v[3], steps.
std::vector<double> IntrinsicsRefiner::State() const {
  std::vector<double> s;
  s.reserve(initial_.size() * 10 + 1);
  s.push_back(static_cast<double>(initial_.size()));
  for (size_t c = 0; c < initial_.size(); ++c) {
    s.insert(s.end(), theta_[c].data(), theta_[c].data() + 3);
    AppendSmallAdamState(adam_[c], &s);
  }
  return s;
}

void IntrinsicsRefiner::RestoreState(const std::vector<double>& s) {
  THROW_CHECK_MSG(!s.empty() && s[0] == static_cast<double>(initial_.size()) && s.size() == initial_.size() * 10 + 1,
                  "the checkpoint's intrinsics state is for " << (s.empty() ? 0.0 : s[0]) << " cameras, this run has "
                                                              << initial_.size());
  size_t o = 1;
  for (size_t c = 0; c < initial_.size(); ++c) {
    for (int i = 0; i < 3; ++i) theta_[c](i) = s[o + i];
    o = ReadSmallAdamState(s, o + 3, &adam_[c]);
  }
}

}  // namespace salientgs
