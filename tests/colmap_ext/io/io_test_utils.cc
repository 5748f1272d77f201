#include "tests/colmap_ext/io/io_test_utils.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <random>
#include <sstream>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/util/file.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace testing {

namespace {

Camera MakeCamera(camera_t id, CameraModelId model, std::mt19937* rng) {
  std::uniform_real_distribution<double> f(400, 900);
  Camera camera = Camera::Create(id, model, f(*rng), 640 + id, 480 + id);
  camera.has_prior_focal_length = id % 2 == 1;
  const CameraModelInfo& info = GetCameraModelInfo(model);
  std::uniform_real_distribution<double> small(-0.02, 0.02);
  for (int idx : info.extra_params_idxs) camera.params[idx] = small(*rng);
  if (model == CameraModelId::kFOV) camera.params[4] = 0.7;
  if (info.focal_idxs.size() == 2) camera.params[info.focal_idxs[1]] *= 1.01;
  return camera;
}

Rigid3d LookAtOrigin(double angle, double radius) {
  const Eigen::Vector3d center(radius * std::cos(angle), 0.3, radius * std::sin(angle));
  const Eigen::Vector3d z = (-center).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.row(0) = x;
  R.row(1) = y;
  R.row(2) = z;
  const Eigen::Quaterniond q(R);
  return Rigid3d(q, -(q * center));
}

}  // namespace

Reconstruction MakeSyntheticReconstruction(const SyntheticModelOptions& options) {
  std::mt19937 rng(options.seed);
  Reconstruction rec;
  const auto& models = AllCameraModels();
  // Cameras with descending ids, images with shuffled ids, to test order keeping.
  std::vector<camera_t> camera_ids;
  for (int c = 0; c < options.num_cameras; ++c) {
    const camera_t id = static_cast<camera_t>(options.num_cameras - c);
    const CameraModelId model = options.all_camera_models
                                    ? models[c % models.size()].id
                                    : (c % 2 == 0 ? CameraModelId::kSimpleRadial : CameraModelId::kPinhole);
    rec.AddCamera(MakeCamera(id, model, &rng));
    camera_ids.push_back(id);
  }
  std::vector<image_t> image_ids;
  for (int i = 0; i < options.num_images; ++i) image_ids.push_back(static_cast<image_t>(3 * i + 2));
  std::shuffle(image_ids.begin(), image_ids.end(), rng);
  for (int i = 0; i < options.num_images; ++i) {
    Image image;
    image.image_id = image_ids[i];
    image.name = "dir/img_" + std::to_string(image.image_id) + ".jpg";
    image.camera_id = camera_ids[i % camera_ids.size()];
    image.cam_from_world = LookAtOrigin(0.4 * i, 5.0);
    rec.AddImage(image);
  }
  std::uniform_real_distribution<double> pos(-1, 1);
  std::uniform_int_distribution<int> color(0, 255);
  std::uniform_real_distribution<double> noise(-0.3, 0.3);
  for (int p = 0; p < options.num_points; ++p) {
    Point3D point;
    point.xyz = Eigen::Vector3d(pos(rng), pos(rng), pos(rng));
    point.color = Eigen::Matrix<uint8_t, 3, 1>(color(rng), color(rng), color(rng));
    double error_sum = 0;
    for (const image_t image_id : rec.ImageIds()) {
      if ((p + image_id) % 3 == 0) continue;  // not seen by every image
      Image& image = rec.GetImage(image_id);
      const Camera& camera = rec.GetCamera(image.camera_id);
      const auto xy = camera.ProjectPoint(image.cam_from_world * point.xyz);
      if (!xy) continue;
      Point2D p2d;
      const Eigen::Vector2d offset(noise(rng), noise(rng));
      p2d.xy = *xy + offset;
      error_sum += offset.norm();
      point.track.push_back({image_id, static_cast<point2D_t>(image.points2D.size())});
      image.points2D.push_back(p2d);
    }
    if (point.track.size() < 2) continue;
    point.error = error_sum / point.track.size();
    // Ids with gaps, as COLMAP's.
    const point3D_t id = rec.AddPoint3D(point, 10 + 2 * p);
    rec.LinkTrack(id);
  }
  for (const image_t image_id : rec.ImageIds()) {
    Image& image = rec.GetImage(image_id);
    for (int k = 0; k < options.num_untriangulated; ++k) {
      Point2D p2d;
      p2d.xy = Eigen::Vector2d(10.25 + k, 20.5 + 3 * k);
      image.points2D.push_back(p2d);
    }
  }
  return rec;
}

std::vector<std::string> SortedLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::sort(lines.begin(), lines.end());
  return lines;
}

void ExpectReconstructionsEqual(const Reconstruction& a, const Reconstruction& b, bool ignore_order) {
  auto sorted = [](auto ids) {
    std::sort(ids.begin(), ids.end());
    return ids;
  };
  if (ignore_order) {
    ASSERT_EQ(sorted(a.CameraIds()), sorted(b.CameraIds()));
    ASSERT_EQ(sorted(a.ImageIds()), sorted(b.ImageIds()));
    ASSERT_EQ(sorted(a.Point3DIds()), sorted(b.Point3DIds()));
  } else {
    ASSERT_EQ(a.CameraIds(), b.CameraIds());
    ASSERT_EQ(a.ImageIds(), b.ImageIds());
    ASSERT_EQ(a.Point3DIds(), b.Point3DIds());
  }
  for (const camera_t id : a.CameraIds()) {
    const Camera& ca = a.GetCamera(id);
    const Camera& cb = b.GetCamera(id);
    EXPECT_EQ(ca.model_id, cb.model_id) << "camera " << id;
    EXPECT_EQ(ca.width, cb.width) << "camera " << id;
    EXPECT_EQ(ca.height, cb.height) << "camera " << id;
    EXPECT_EQ(ca.params, cb.params) << "camera " << id;
  }
  for (const image_t id : a.ImageIds()) {
    const Image& ia = a.GetImage(id);
    const Image& ib = b.GetImage(id);
    EXPECT_EQ(ia.name, ib.name);
    EXPECT_EQ(ia.camera_id, ib.camera_id) << "image " << id;
    EXPECT_EQ(ia.cam_from_world.rotation.coeffs(), ib.cam_from_world.rotation.coeffs()) << "image " << id;
    EXPECT_EQ(ia.cam_from_world.translation, ib.cam_from_world.translation) << "image " << id;
    ASSERT_EQ(ia.points2D.size(), ib.points2D.size()) << "image " << id;
    for (size_t k = 0; k < ia.points2D.size(); ++k) {
      EXPECT_EQ(ia.points2D[k].xy, ib.points2D[k].xy) << "image " << id << " point " << k;
      EXPECT_EQ(ia.points2D[k].point3D_id, ib.points2D[k].point3D_id) << "image " << id << " point " << k;
    }
  }
  for (const point3D_t id : a.Point3DIds()) {
    const Point3D& pa = a.GetPoint3D(id);
    const Point3D& pb = b.GetPoint3D(id);
    EXPECT_EQ(pa.xyz, pb.xyz) << "point " << id;
    EXPECT_EQ(pa.color, pb.color) << "point " << id;
    EXPECT_EQ(pa.error, pb.error) << "point " << id;
    ASSERT_EQ(pa.track.size(), pb.track.size()) << "point " << id;
    for (size_t k = 0; k < pa.track.size(); ++k) {
      EXPECT_EQ(pa.track[k].image_id, pb.track[k].image_id);
      EXPECT_EQ(pa.track[k].point2D_idx, pb.track[k].point2D_idx);
    }
  }
}

std::string ReadBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream ss;
  ss << file.rdbuf();
  return ss.str();
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string RunColmapForTest(const std::string& command, const std::vector<std::string>& args) {
  static int counter = 0;
  ColmapRunOptions options;
  options.log_path = (std::filesystem::temp_directory_path() /
                      ("salientgs_io_test_" + std::to_string(getpid()) + "_" + std::to_string(counter++) + ".log"))
                         .string();
  RunColmapCommand(command, args, options);
  const std::string log = ReadBytes(options.log_path);
  std::error_code ec;
  std::filesystem::remove(options.log_path, ec);
  return log;
}

}  // namespace testing
}  // namespace salientgs
