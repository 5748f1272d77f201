// Helpers shared by the binary and text model readers/writers.
#pragma once

#include <string>

#include <Eigen/Geometry>

#include "colmap_ext/io/reconstruction.h"

namespace salientgs {
namespace internal {

// COLMAP normalises the quaternion on read and on write. Re-normalising an
// already unit quaternion can change its last bit, so we only normalise when
// the norm is off by more than rounding; that keeps re-written COLMAP files
// byte-identical. Throws (naming `source`) for a zero or non-finite qvec.
Eigen::Quaterniond QuaternionFromFileQvec(double qw, double qx, double qy, double qz,
                                          const std::string& source, image_t image_id);
Eigen::Vector4d FileQvecFromQuaternion(const Eigen::Quaterniond& q);

// Reads a whole file into memory; throws naming `what` and the path.
std::string ReadWholeFile(const std::string& path, const std::string& what);

}  // namespace internal
}  // namespace salientgs
