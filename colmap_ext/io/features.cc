#include "colmap_ext/io/features.h"

#include <utility>

#include <Eigen/Dense>

namespace salientgs {

TwoViewGeometry TwoViewGeometry::Inverse() const {
  TwoViewGeometry inv = *this;
  inv.F = F.transpose();
  inv.E = E.transpose();
  // COLMAP 3.8 inverts H unconditionally, which turns an unestimated (zero)
  // H into NaNs; we keep a zero H zero.
  inv.H = H.isZero(0) ? Eigen::Matrix3d::Zero() : Eigen::Matrix3d(H.inverse());
  // Relative pose (q, t) of camera 2 w.r.t. camera 1 -> (q^-1, -R(q)^T t).
  // An unset pose (all zeros) stays all zeros.
  if (!qvec.isZero(0)) {
    // As COLMAP's InvertPose: conjugate the stored qvec as is, rotate with its unit version.
    inv.qvec = Eigen::Vector4d(qvec(0), -qvec(1), -qvec(2), -qvec(3));
    const Eigen::Quaterniond q_inv =
        Eigen::Quaterniond(inv.qvec(0), inv.qvec(1), inv.qvec(2), inv.qvec(3)).normalized();
    inv.tvec = -(q_inv * tvec);
  } else {
    inv.tvec = -tvec;
  }
  for (FeatureMatch& m : inv.inlier_matches) std::swap(m.point2D_idx1, m.point2D_idx2);
  return inv;
}

}  // namespace salientgs
