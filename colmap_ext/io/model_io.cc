#include "colmap_ext/io/model_io.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "colmap_ext/io/model_io_internal.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace internal {

Eigen::Quaterniond QuaternionFromFileQvec(double qw, double qx, double qy, double qz,
                                          const std::string& source, image_t image_id) {
  const Eigen::Vector4d q(qw, qx, qy, qz);
  if (!q.allFinite()) {
    THROW_ERROR(source << ": image " << image_id << " has a non-finite quaternion");
  }
  const double norm = q.norm();
  if (!(norm > 1e-12)) THROW_ERROR(source << ": image " << image_id << " has a zero quaternion");
  Eigen::Quaterniond quat(qw, qx, qy, qz);
  if (std::abs(norm - 1.0) > 1e-12) quat.normalize();
  return quat;
}

Eigen::Vector4d FileQvecFromQuaternion(const Eigen::Quaterniond& q) {
  Eigen::Vector4d qvec(q.w(), q.x(), q.y(), q.z());
  const double norm = qvec.norm();
  if (norm > 0 && std::abs(norm - 1.0) > 1e-12) qvec /= norm;
  return qvec;
}

std::string ReadWholeFile(const std::string& path, const std::string& what) {
  if (!ExistsFile(path)) THROW_ERROR(what << " " << path << " does not exist or is not a file");
  std::ifstream file(path, std::ios::binary);
  if (!file) THROW_ERROR(what << " " << path << " cannot be opened for reading");
  std::ostringstream ss;
  ss << file.rdbuf();
  if (file.bad()) THROW_ERROR(what << " " << path << ": read error");
  return ss.str();
}

}  // namespace internal

namespace {

bool HasAllFiles(const std::string& dir, const std::string& ext) {
  return ExistsFile(JoinPaths(dir, "cameras" + ext)) && ExistsFile(JoinPaths(dir, "images" + ext)) &&
         ExistsFile(JoinPaths(dir, "points3D" + ext));
}

// The files must describe one consistent model; name the folder in the error.
void VerifyReadModel(const std::string& dir, const Reconstruction& reconstruction) {
  try {
    reconstruction.Verify();
  } catch (const Error& e) {
    THROW_ERROR("Sparse model " << dir << " is inconsistent: " << e.what());
  }
}

}  // namespace

Reconstruction ReadModel(const std::string& dir) {
  RequireDir(dir, "Sparse model folder");
  if (HasAllFiles(dir, ".bin")) return ReadModelBinary(dir);
  if (HasAllFiles(dir, ".txt")) return ReadModelText(dir);
  THROW_ERROR("Sparse model folder " << dir
              << " holds neither cameras.bin, images.bin, points3D.bin nor cameras.txt, "
                 "images.txt, points3D.txt");
}

Reconstruction ReadModelBinary(const std::string& dir) {
  Reconstruction reconstruction;
  ReadCamerasBinary(JoinPaths(dir, "cameras.bin"), &reconstruction);
  ReadImagesBinary(JoinPaths(dir, "images.bin"), &reconstruction);
  ReadPoints3DBinary(JoinPaths(dir, "points3D.bin"), &reconstruction);
  VerifyReadModel(dir, reconstruction);
  return reconstruction;
}

Reconstruction ReadModelText(const std::string& dir) {
  Reconstruction reconstruction;
  ReadCamerasText(JoinPaths(dir, "cameras.txt"), &reconstruction);
  ReadImagesText(JoinPaths(dir, "images.txt"), &reconstruction);
  ReadPoints3DText(JoinPaths(dir, "points3D.txt"), &reconstruction);
  VerifyReadModel(dir, reconstruction);
  return reconstruction;
}

void WriteModel(const std::string& dir, const Reconstruction& reconstruction, ModelFormat format) {
  CreateDirIfNotExists(dir);
  if (format == ModelFormat::kBinary) {
    WriteCamerasBinary(JoinPaths(dir, "cameras.bin"), reconstruction);
    WriteImagesBinary(JoinPaths(dir, "images.bin"), reconstruction);
    WritePoints3DBinary(JoinPaths(dir, "points3D.bin"), reconstruction);
  } else {
    WriteCamerasText(JoinPaths(dir, "cameras.txt"), reconstruction);
    WriteImagesText(JoinPaths(dir, "images.txt"), reconstruction);
    WritePoints3DText(JoinPaths(dir, "points3D.txt"), reconstruction);
  }
}

void WriteModelAtomically(const std::string& dir, const Reconstruction& reconstruction,
                          ModelFormat format) {
  WriteDirAtomically(dir, [&](const std::string& tmp_dir) {
    WriteModel(tmp_dir, reconstruction, format);
  });
}

}  // namespace salientgs
