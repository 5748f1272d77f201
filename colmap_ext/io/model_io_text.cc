// cameras.txt / images.txt / points3D.txt as COLMAP 3.8 reads and writes them
// (colmap_interface.md section 8.4): '#' comment headers, single spaces, 17
// significant digits, two lines per image.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/io/model_io_internal.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace salientgs {
namespace {

// Line-oriented reader that names the file and line in every error.
class TextReader {
 public:
  // `text` is the content of `path` (which names it in errors).
  TextReader(std::string text, const std::string& path) : path_(path), text_(std::move(text)) {}

  // Next line (without '\n', trimmed); false at the end of the file.
  bool NextLine(std::string* line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    *line = Trim(text_.substr(pos_, end - pos_));
    pos_ = end + 1;
    ++line_number_;
    return true;
  }
  // Next line that is neither empty nor a comment.
  bool NextDataLine(std::string* line) {
    while (NextLine(line)) {
      if (!line->empty() && (*line)[0] != '#') return true;
    }
    return false;
  }

  [[noreturn]] void Fail(const std::string& message) const {
    THROW_ERROR(path_ << " line " << line_number_ << ": " << message);
  }

  double ParseDouble(const std::string& token, const char* what) const {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (token.empty() || end != token.c_str() + token.size() || errno == ERANGE) {
      // ERANGE also flags denormals, which are valid values: accept those.
      if (!(errno == ERANGE && end == token.c_str() + token.size() && std::abs(v) < 1)) {
        Fail(std::string("cannot parse ") + what + " '" + token + "' as a number");
      }
    }
    // strtod reads "inf" and "nan"; no field of a model may hold them (as the binary reader).
    if (!std::isfinite(v)) Fail(std::string(what) + " '" + token + "' is not a finite number");
    return v;
  }

  uint64_t ParseUnsigned(const std::string& token, const char* what, uint64_t max) const {
    errno = 0;
    char* end = nullptr;
    if (token.empty() || token[0] == '-' || token[0] == '+') {
      Fail(std::string("cannot parse ") + what + " '" + token + "' as a non-negative integer");
    }
    const unsigned long long v = std::strtoull(token.c_str(), &end, 10);
    if (end != token.c_str() + token.size() || errno == ERANGE || v > max) {
      Fail(std::string("cannot parse ") + what + " '" + token + "' as an integer in [0, " +
           std::to_string(max) + "]");
    }
    return v;
  }

  // Runs f, prefixing record-level errors (duplicate ids, bad camera) with the position.
  template <typename F>
  void WithPosition(F&& f) const {
    try {
      f();
    } catch (const Error& e) {
      const std::string msg = e.what();
      if (msg.find(path_) != std::string::npos) throw;
      Fail(msg);
    }
  }

 private:
  std::string path_;
  std::string text_;
  size_t pos_ = 0;
  size_t line_number_ = 0;
};

std::vector<std::string> Tokens(const std::string& line) { return Split(line, " \t", true); }

void WriteTextAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    if (!file) THROW_ERROR("Cannot open " << tmp << " for writing");
    file << text;
    file.close();
    if (!file) THROW_ERROR("Cannot write " << path << " (disk full?)");
  });
}

// COLMAP joins fields with " " and drops the trailing space of the list.
std::string DropTrailingSpace(const std::string& s) {
  return s.empty() ? s : s.substr(0, s.size() - 1);
}

}  // namespace

void ReadCamerasText(const std::string& path, Reconstruction* reconstruction) {
  ParseCamerasText(internal::ReadWholeFile(path, "Cameras file"), path, reconstruction);
}

void ParseCamerasText(const std::string& text, const std::string& path, Reconstruction* reconstruction) {
  TextReader in(text, path);
  std::string line;
  while (in.NextDataLine(&line)) {
    const std::vector<std::string> t = Tokens(line);
    if (t.size() < 4) in.Fail("expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS..., got '" + line + "'");
    Camera camera;
    camera.camera_id = static_cast<camera_t>(in.ParseUnsigned(t[0], "CAMERA_ID", 0xFFFFFFFFull));
    in.WithPosition([&] { camera.model_id = CameraModelIdFromName(t[1]); });
    camera.width = in.ParseUnsigned(t[2], "WIDTH", ~0ull);
    camera.height = in.ParseUnsigned(t[3], "HEIGHT", ~0ull);
    for (size_t i = 4; i < t.size(); ++i) camera.params.push_back(in.ParseDouble(t[i], "camera parameter"));
    in.WithPosition([&] {
      camera.Verify();
      reconstruction->AddCamera(std::move(camera));
    });
  }
}

void ReadImagesText(const std::string& path, Reconstruction* reconstruction) {
  ParseImagesText(internal::ReadWholeFile(path, "Images file"), path, reconstruction);
}

void ParseImagesText(const std::string& text, const std::string& path, Reconstruction* reconstruction) {
  TextReader in(text, path);
  std::string line;
  while (in.NextDataLine(&line)) {
    const std::vector<std::string> t = Tokens(line);
    if (t.size() != 10) {
      in.Fail("expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME (10 fields, names without "
              "spaces), got " + std::to_string(t.size()) + " fields");
    }
    Image image;
    image.image_id = static_cast<image_t>(in.ParseUnsigned(t[0], "IMAGE_ID", 0xFFFFFFFFull));
    double q[4];
    for (int k = 0; k < 4; ++k) q[k] = in.ParseDouble(t[1 + k], "quaternion");
    in.WithPosition([&] {
      image.cam_from_world.rotation =
          internal::QuaternionFromFileQvec(q[0], q[1], q[2], q[3], path, image.image_id);
    });
    for (int k = 0; k < 3; ++k) image.cam_from_world.translation(k) = in.ParseDouble(t[5 + k], "translation");
    image.camera_id = static_cast<camera_t>(in.ParseUnsigned(t[8], "CAMERA_ID", 0xFFFFFFFFull));
    image.name = t[9];
    // The second line holds the 2D points; it is present even when empty.
    // (COLMAP drops an image whose second line is missing at the end of the
    // file; we read it as an image without 2D points.)
    if (in.NextLine(&line)) {
      const std::vector<std::string> p = Tokens(line);
      if (p.size() % 3 != 0) {
        in.Fail("expected (X, Y, POINT3D_ID) triples for image " + std::to_string(image.image_id) +
                ", got " + std::to_string(p.size()) + " fields");
      }
      image.points2D.resize(p.size() / 3);
      for (size_t i = 0; i < image.points2D.size(); ++i) {
        Point2D& point = image.points2D[i];
        point.xy.x() = in.ParseDouble(p[3 * i], "point2D X");
        point.xy.y() = in.ParseDouble(p[3 * i + 1], "point2D Y");
        const std::string& id = p[3 * i + 2];
        point.point3D_id = id == "-1" ? kInvalidPoint3DId : in.ParseUnsigned(id, "POINT3D_ID", ~0ull);
      }
    }
    in.WithPosition([&] { reconstruction->AddImage(std::move(image)); });
  }
}

void ReadPoints3DText(const std::string& path, Reconstruction* reconstruction) {
  ParsePoints3DText(internal::ReadWholeFile(path, "Points3D file"), path, reconstruction);
}

void ParsePoints3DText(const std::string& text, const std::string& path, Reconstruction* reconstruction) {
  TextReader in(text, path);
  std::string line;
  while (in.NextDataLine(&line)) {
    const std::vector<std::string> t = Tokens(line);
    if (t.size() < 8 || (t.size() - 8) % 2 != 0) {
      in.Fail("expected POINT3D_ID X Y Z R G B ERROR (IMAGE_ID POINT2D_IDX)..., got " +
              std::to_string(t.size()) + " fields");
    }
    Point3D point;
    const point3D_t id = in.ParseUnsigned(t[0], "POINT3D_ID", kInvalidPoint3DId - 1);
    if (id == 0) in.Fail("3D point id 0 is not valid (COLMAP's ids start at 1)");
    for (int k = 0; k < 3; ++k) point.xyz(k) = in.ParseDouble(t[1 + k], "coordinate");
    for (int k = 0; k < 3; ++k) point.color(k) = static_cast<uint8_t>(in.ParseUnsigned(t[4 + k], "color", 255));
    point.error = in.ParseDouble(t[7], "ERROR");
    point.track.resize((t.size() - 8) / 2);
    for (size_t i = 0; i < point.track.size(); ++i) {
      point.track[i].image_id = static_cast<image_t>(in.ParseUnsigned(t[8 + 2 * i], "IMAGE_ID", 0xFFFFFFFFull));
      point.track[i].point2D_idx =
          static_cast<point2D_t>(in.ParseUnsigned(t[9 + 2 * i], "POINT2D_IDX", 0xFFFFFFFFull));
    }
    in.WithPosition([&] { reconstruction->AddPoint3D(std::move(point), id); });
  }
}

void WriteCamerasText(const std::string& path, const Reconstruction& reconstruction) {
  std::ostringstream file;
  file.precision(17);
  file << "# Camera list with one line of data per camera:\n";
  file << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  file << "# Number of cameras: " << reconstruction.NumCameras() << "\n";
  for (const camera_t id : reconstruction.CameraIds()) {
    const Camera& camera = reconstruction.GetCamera(id);
    std::ostringstream line;
    line.precision(17);
    line << id << " " << camera.ModelName() << " " << camera.width << " " << camera.height << " ";
    for (const double p : camera.params) line << p << " ";
    file << DropTrailingSpace(line.str()) << "\n";
  }
  WriteTextAtomically(path, file.str());
}

void WriteImagesText(const std::string& path, const Reconstruction& reconstruction) {
  size_t num_observations = 0;
  for (const auto& [id, image] : reconstruction.Images()) num_observations += image.NumPoints3D();
  const double mean_observations =
      reconstruction.NumImages() == 0 ? 0.0 : num_observations / static_cast<double>(reconstruction.NumImages());
  std::ostringstream file;
  file.precision(17);
  file << "# Image list with two lines of data per image:\n";
  file << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n";
  file << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  file << "# Number of images: " << reconstruction.NumImages()
       << ", mean observations per image: " << mean_observations << "\n";
  for (const image_t id : reconstruction.ImageIds()) {
    const Image& image = reconstruction.GetImage(id);
    if (image.name.empty() || image.name.find_first_of(" \t\r\n") != std::string::npos) {
      THROW_ERROR("Cannot write " << path << ": image " << id << " name '" << image.name
                                  << "' is empty or contains whitespace, which the text format "
                                     "cannot represent (use the binary format)");
    }
    std::ostringstream line;
    line.precision(17);
    const Eigen::Vector4d qvec = internal::FileQvecFromQuaternion(image.cam_from_world.rotation);
    const Eigen::Vector3d& t = image.cam_from_world.translation;
    line << id << " " << qvec(0) << " " << qvec(1) << " " << qvec(2) << " " << qvec(3) << " " << t(0)
         << " " << t(1) << " " << t(2) << " " << image.camera_id << " " << image.name;
    file << line.str() << "\n";
    std::ostringstream points;
    points.precision(17);
    for (const Point2D& p : image.points2D) {
      points << p.xy.x() << " " << p.xy.y() << " ";
      if (p.HasPoint3D()) {
        points << p.point3D_id << " ";
      } else {
        points << -1 << " ";
      }
    }
    file << DropTrailingSpace(points.str()) << "\n";
  }
  WriteTextAtomically(path, file.str());
}

void WritePoints3DText(const std::string& path, const Reconstruction& reconstruction) {
  const size_t num_points = reconstruction.NumPoints3D();
  const double mean_track_length =
      num_points == 0 ? 0.0 : reconstruction.ComputeNumObservations() / static_cast<double>(num_points);
  std::ostringstream file;
  file.precision(17);
  file << "# 3D point list with one line of data per point:\n";
  file << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  file << "# Number of points: " << num_points << ", mean track length: " << mean_track_length << "\n";
  for (const point3D_t id : reconstruction.Point3DIds()) {
    const Point3D& point = reconstruction.GetPoint3D(id);
    file << id << " " << point.xyz(0) << " " << point.xyz(1) << " " << point.xyz(2) << " "
         << static_cast<int>(point.color(0)) << " " << static_cast<int>(point.color(1)) << " "
         << static_cast<int>(point.color(2)) << " " << point.error << " ";
    std::ostringstream track;
    for (const TrackElement& el : point.track) track << el.image_id << " " << el.point2D_idx << " ";
    file << DropTrailingSpace(track.str()) << "\n";
  }
  WriteTextAtomically(path, file.str());
}

}  // namespace salientgs
