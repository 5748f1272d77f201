// cameras.bin / images.bin / points3D.bin exactly as COLMAP 3.8 writes them:
// little-endian, packed, counts as uint64 (colmap_interface.md section 8).
#include <cmath>
#include <cstring>
#include <fstream>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/io/model_io_internal.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the .bin I/O assumes a little-endian host");

// Bounds-checked cursor over the file bytes: every read and every count is
// checked against the bytes left, so truncated or garbage input is an error,
// never an out-of-range read or a huge allocation.
class ByteReader {
 public:
  ByteReader(const std::string& bytes, const std::string& source) : bytes_(bytes), source_(source) {}

  template <typename T>
  T Read(const char* what) {
    if (Remaining() < sizeof(T)) {
      THROW_ERROR(source_ << " is truncated: " << what << " at byte " << pos_ << " needs "
                          << sizeof(T) << " bytes, " << Remaining() << " left");
    }
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  // A record count that promises at least `min_record_bytes` per record.
  uint64_t ReadCount(const char* what, uint64_t min_record_bytes) {
    const uint64_t count = Read<uint64_t>(what);
    if (min_record_bytes > 0 && count > Remaining() / min_record_bytes) {
      THROW_ERROR(source_ << " is corrupt or truncated: " << what << " is " << count
                          << " but only " << Remaining() << " bytes are left (at least "
                          << min_record_bytes << " per record)");
    }
    return count;
  }

  std::string ReadNulTerminated(const char* what) {
    const void* end = std::memchr(bytes_.data() + pos_, '\0', Remaining());
    if (end == nullptr) {
      THROW_ERROR(source_ << " is truncated: " << what << " at byte " << pos_
                          << " has no terminating NUL");
    }
    const size_t len = static_cast<const char*>(end) - (bytes_.data() + pos_);
    std::string s(bytes_.data() + pos_, len);
    pos_ += len + 1;
    return s;
  }

  size_t Remaining() const { return bytes_.size() - pos_; }
  size_t Position() const { return pos_; }
  const std::string& source() const { return source_; }

  void ExpectEnd() const {
    if (Remaining() != 0) {
      THROW_ERROR(source_ << " has " << Remaining() << " unexpected trailing bytes after the last "
                          << "record (at byte " << pos_ << ")");
    }
  }

 private:
  const std::string& bytes_;
  const std::string& source_;
  size_t pos_ = 0;
};

class ByteWriter {
 public:
  template <typename T>
  void Write(const T& value) {
    const char* p = reinterpret_cast<const char*>(&value);
    bytes_.append(p, sizeof(T));
  }
  void WriteNulTerminated(const std::string& s) {
    bytes_.append(s);
    bytes_.push_back('\0');
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

void WriteBytesAtomically(const std::string& path, const std::string& bytes) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    if (!file) THROW_ERROR("Cannot open " << tmp << " for writing");
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    file.close();
    if (!file) THROW_ERROR("Cannot write " << path << " (disk full?)");
  });
}

// Rethrow a record-level error (e.g. a duplicate id) with the file named.
template <typename F>
void WithSource(const std::string& source, F&& f) {
  try {
    f();
  } catch (const Error& e) {
    const std::string msg = e.what();
    if (msg.find(source) != std::string::npos) throw;
    THROW_ERROR(source << ": " << msg);
  }
}

}  // namespace

void ParseCamerasBinary(const std::string& bytes, const std::string& source,
                        Reconstruction* reconstruction) {
  ByteReader in(bytes, source);
  // camera_id, model_id, width, height and at least 3 parameters.
  const uint64_t num_cameras = in.ReadCount("number of cameras", 4 + 4 + 8 + 8 + 3 * 8);
  for (uint64_t i = 0; i < num_cameras; ++i) {
    Camera camera;
    camera.camera_id = in.Read<camera_t>("camera_id");
    const int32_t model_id = in.Read<int32_t>("model_id");
    if (!ExistsCameraModelWithId(model_id)) {
      THROW_ERROR(source << ": camera " << camera.camera_id << " has unknown camera model id "
                         << model_id << " (COLMAP 3.8 knows ids 0-10)");
    }
    camera.model_id = static_cast<CameraModelId>(model_id);
    camera.width = in.Read<uint64_t>("width");
    camera.height = in.Read<uint64_t>("height");
    const int num_params = CameraModelNumParams(camera.model_id);
    camera.params.resize(num_params);
    for (int p = 0; p < num_params; ++p) camera.params[p] = in.Read<double>("camera parameter");
    WithSource(source, [&] {
      camera.Verify();
      reconstruction->AddCamera(std::move(camera));
    });
  }
  in.ExpectEnd();
}

void ParseImagesBinary(const std::string& bytes, const std::string& source,
                       Reconstruction* reconstruction) {
  ByteReader in(bytes, source);
  // image_id, qvec, tvec, camera_id, NUL, number of points.
  const uint64_t num_images = in.ReadCount("number of images", 4 + 7 * 8 + 4 + 1 + 8);
  for (uint64_t i = 0; i < num_images; ++i) {
    Image image;
    image.image_id = in.Read<image_t>("image_id");
    double q[4];
    for (double& v : q) v = in.Read<double>("qvec");
    image.cam_from_world.rotation =
        internal::QuaternionFromFileQvec(q[0], q[1], q[2], q[3], source, image.image_id);
    for (int k = 0; k < 3; ++k) image.cam_from_world.translation(k) = in.Read<double>("tvec");
    if (!image.cam_from_world.translation.allFinite()) {
      THROW_ERROR(source << ": image " << image.image_id << " has a non-finite translation");
    }
    image.camera_id = in.Read<camera_t>("camera_id");
    image.name = in.ReadNulTerminated("image name");
    const uint64_t num_points2D = in.ReadCount("number of 2D points", 8 + 8 + 8);
    image.points2D.resize(num_points2D);
    for (Point2D& p : image.points2D) {
      p.xy.x() = in.Read<double>("point2D x");
      p.xy.y() = in.Read<double>("point2D y");
      p.point3D_id = in.Read<point3D_t>("point2D point3D_id");
      if (!p.xy.allFinite()) {
        THROW_ERROR(source << ": image " << image.image_id << " has a non-finite 2D point");
      }
    }
    WithSource(source, [&] { reconstruction->AddImage(std::move(image)); });
  }
  in.ExpectEnd();
}

void ParsePoints3DBinary(const std::string& bytes, const std::string& source,
                         Reconstruction* reconstruction) {
  ByteReader in(bytes, source);
  // id, xyz, rgb, error, track length.
  const uint64_t num_points = in.ReadCount("number of 3D points", 8 + 24 + 3 + 8 + 8);
  for (uint64_t i = 0; i < num_points; ++i) {
    Point3D point;
    const point3D_t id = in.Read<point3D_t>("point3D_id");
    if (id == 0 || id == kInvalidPoint3DId) {
      THROW_ERROR(source << ": 3D point record " << i << " has the invalid id " << id);
    }
    for (int k = 0; k < 3; ++k) point.xyz(k) = in.Read<double>("xyz");
    for (int k = 0; k < 3; ++k) point.color(k) = in.Read<uint8_t>("color");
    point.error = in.Read<double>("error");
    if (!point.xyz.allFinite() || !std::isfinite(point.error)) {
      THROW_ERROR(source << ": 3D point " << id << " has a non-finite position or error");
    }
    const uint64_t track_length = in.ReadCount("track length", 4 + 4);
    point.track.resize(track_length);
    for (TrackElement& el : point.track) {
      el.image_id = in.Read<image_t>("track image_id");
      el.point2D_idx = in.Read<point2D_t>("track point2D_idx");
    }
    WithSource(source, [&] { reconstruction->AddPoint3D(std::move(point), id); });
  }
  in.ExpectEnd();
}

void ReadCamerasBinary(const std::string& path, Reconstruction* reconstruction) {
  ParseCamerasBinary(internal::ReadWholeFile(path, "Cameras file"), path, reconstruction);
}

void ReadImagesBinary(const std::string& path, Reconstruction* reconstruction) {
  ParseImagesBinary(internal::ReadWholeFile(path, "Images file"), path, reconstruction);
}

void ReadPoints3DBinary(const std::string& path, Reconstruction* reconstruction) {
  ParsePoints3DBinary(internal::ReadWholeFile(path, "Points3D file"), path, reconstruction);
}

void WriteCamerasBinary(const std::string& path, const Reconstruction& reconstruction) {
  ByteWriter out;
  out.Write<uint64_t>(reconstruction.NumCameras());
  for (const camera_t id : reconstruction.CameraIds()) {
    const Camera& camera = reconstruction.GetCamera(id);
    const int num_params = CameraModelNumParams(camera.model_id);  // throws for an unknown id
    if (static_cast<int>(camera.params.size()) != num_params) {
      THROW_ERROR("Cannot write " << path << ": camera " << id << " (" << camera.ModelName()
                                  << ") has " << camera.params.size() << " parameters, expected "
                                  << num_params);
    }
    out.Write<camera_t>(camera.camera_id);
    out.Write<int32_t>(static_cast<int32_t>(camera.model_id));
    out.Write<uint64_t>(camera.width);
    out.Write<uint64_t>(camera.height);
    for (const double p : camera.params) out.Write<double>(p);
  }
  WriteBytesAtomically(path, out.bytes());
}

void WriteImagesBinary(const std::string& path, const Reconstruction& reconstruction) {
  ByteWriter out;
  out.Write<uint64_t>(reconstruction.NumImages());
  for (const image_t id : reconstruction.ImageIds()) {
    const Image& image = reconstruction.GetImage(id);
    if (image.name.find('\0') != std::string::npos) {
      THROW_ERROR("Cannot write " << path << ": image " << id << " has a NUL in its name");
    }
    out.Write<image_t>(image.image_id);
    const Eigen::Vector4d qvec = internal::FileQvecFromQuaternion(image.cam_from_world.rotation);
    for (int k = 0; k < 4; ++k) out.Write<double>(qvec(k));
    for (int k = 0; k < 3; ++k) out.Write<double>(image.cam_from_world.translation(k));
    out.Write<camera_t>(image.camera_id);
    out.WriteNulTerminated(image.name);
    out.Write<uint64_t>(image.points2D.size());
    for (const Point2D& p : image.points2D) {
      out.Write<double>(p.xy.x());
      out.Write<double>(p.xy.y());
      out.Write<point3D_t>(p.point3D_id);
    }
  }
  WriteBytesAtomically(path, out.bytes());
}

void WritePoints3DBinary(const std::string& path, const Reconstruction& reconstruction) {
  ByteWriter out;
  out.Write<uint64_t>(reconstruction.NumPoints3D());
  for (const point3D_t id : reconstruction.Point3DIds()) {
    const Point3D& point = reconstruction.GetPoint3D(id);
    out.Write<point3D_t>(id);
    for (int k = 0; k < 3; ++k) out.Write<double>(point.xyz(k));
    for (int k = 0; k < 3; ++k) out.Write<uint8_t>(point.color(k));
    out.Write<double>(point.error);
    out.Write<uint64_t>(point.track.size());
    for (const TrackElement& el : point.track) {
      out.Write<image_t>(el.image_id);
      out.Write<point2D_t>(el.point2D_idx);
    }
  }
  WriteBytesAtomically(path, out.bytes());
}

}  // namespace salientgs
