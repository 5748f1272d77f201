// The bilinear direction residual of BATA (Zhuang et al. 2018), r = u - s (b - a):
// the unit direction u from position a should point at position b, with a free
// scale s > 0 per residual. Translation averaging ties camera centres with it,
// global positioning a camera centre to a track point.
#pragma once

#include <ceres/ceres.h>
#include <Eigen/Core>

namespace salientgs {

struct BataCost {
  explicit BataCost(const Eigen::Vector3d& u) : u_(u) {}
  template <typename T>
  bool operator()(const T* a, const T* b, const T* s, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = T(u_(k)) - s[0] * (b[k] - a[k]);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& u) {
    return new ceres::AutoDiffCostFunction<BataCost, 3, 3, 3, 1>(new BataCost(u));
  }
  Eigen::Vector3d u_;
};

}  // namespace salientgs
