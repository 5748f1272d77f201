#include "tests/gs_trainer/tiny_scene.h"

#include <cmath>
#include <random>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "gs_trainer/render/cpu/sh.h"

namespace salientgs {
namespace testing {
namespace {

// cam_from_world of a camera at `center` looking at the origin, +z up in the world.
Rigid3d LookAtOrigin(const Eigen::Vector3d& center) {
  const Eigen::Vector3d z = (-center).normalized();
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d y = (-up + up.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d R;
  R.row(0) = x;
  R.row(1) = y;
  R.row(2) = z;
  return Rigid3d(Eigen::Quaterniond(R), -R * center);
}

}  // namespace

TinyScene MakeTinyScene(int num_views, int width, int height, int num_gaussians, int seed) {
  TinyScene tiny;
  tiny.width = width;
  tiny.height = height;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), c01(0, 1);
  GaussianParams& gt = tiny.ground_truth;
  gt.sh_degree = 3;
  gt.Resize(num_gaussians);
  const int K = gt.K();
  for (int i = 0; i < num_gaussians; ++i) {
    for (int a = 0; a < 3; ++a) {
      gt.means[i * 3 + a] = static_cast<float>(0.7 * u(rng));
      gt.log_scales[i * 3 + a] = static_cast<float>(std::log(0.08 + 0.12 * c01(rng)));
      gt.sh[(i * K) * 3 + a] = static_cast<float>((c01(rng) - 0.5) / cpu::kShC0);
    }
    for (int a = 0; a < 4; ++a) gt.quats[i * 4 + a] = static_cast<float>(u(rng) + (a == 0 ? 1.0 : 0.0));
    gt.opacity_logits[i] = 2.0f;
  }

  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = width;
  camera.height = height;
  const double f = 0.9 * width;
  camera.params = {f, f, width / 2.0, height / 2.0};
  tiny.reconstruction.AddCamera(camera);

  std::unique_ptr<Backend> renderer = CreateCpuBackend(false);
  renderer->Initialize(gt, gt.Size());
  for (int v = 0; v < num_views; ++v) {
    const double angle = 2 * M_PI * v / num_views;
    const Eigen::Vector3d center(3.0 * std::cos(angle), 3.0 * std::sin(angle), 0.8 + 0.3 * std::sin(3 * angle));
    Image image;
    image.image_id = v + 1;
    image.camera_id = 1;
    char name[32];
    std::snprintf(name, sizeof(name), "view_%02d.png", v);
    image.name = name;
    image.cam_from_world = LookAtOrigin(center);
    RenderOutput out;
    renderer->Render(MakeRenderCamera(camera, image.cam_from_world, 1), 3, {0, 0, 0}, &out);
    // Quantise like an 8-bit image file would.
    for (float& x : out.rgb) x = std::round(std::min(1.f, std::max(0.f, x)) * 255.f) / 255.f;
    tiny.images.push_back(out.rgb);
    tiny.reconstruction.AddImage(image);
  }
  // Sparse points: noisy copies of the Gaussian centres, grey, observed by every view they
  // project into with 0.5 px of keypoint noise (the BA term's tracks).
  std::normal_distribution<double> pixel_noise(0, 0.5);
  for (int i = 0; i < num_gaussians; ++i) {
    for (int j = 0; j < 4; ++j) {
      Point3D p;
      for (int a = 0; a < 3; ++a) p.xyz(a) = gt.means[i * 3 + a] + 0.08 * u(rng);
      p.color = Eigen::Matrix<uint8_t, 3, 1>(128, 128, 128);
      for (image_t id : tiny.reconstruction.ImageIds()) {
        Image& image = tiny.reconstruction.GetImage(id);
        const Eigen::Vector3d x = image.cam_from_world * p.xyz;
        if (x.z() <= 0.1) continue;
        const Eigen::Vector2d xy(f * x.x() / x.z() + width / 2.0 + pixel_noise(rng),
                                 f * x.y() / x.z() + height / 2.0 + pixel_noise(rng));
        if (xy.x() < 0 || xy.y() < 0 || xy.x() >= width || xy.y() >= height) continue;
        Point2D p2;
        p2.xy = xy;
        image.points2D.push_back(p2);
        p.track.push_back({id, static_cast<point2D_t>(image.points2D.size() - 1)});
      }
      tiny.reconstruction.LinkTrack(tiny.reconstruction.AddPoint3D(p));
    }
  }
  return tiny;
}

TrainingScene MakeTinyTrainingScene(const TinyScene& tiny, bool eval) {
  std::vector<TrainingView> views;
  const Camera& camera = tiny.reconstruction.GetCamera(1);
  for (image_t id : tiny.reconstruction.ImageIds()) {
    const Image& image = tiny.reconstruction.GetImage(id);
    TrainingView v;
    v.image_id = id;
    v.camera_id = image.camera_id;
    v.name = image.name;
    v.camera = MakeRenderCamera(camera, image.cam_from_world, 1);
    v.rgb = tiny.images[id - 1];
    views.push_back(v);
  }
  SceneLoadOptions options;
  options.eval = eval;
  return AssembleTrainingScene(tiny.reconstruction, views, options);
}

void WriteTinyScene(const TinyScene& tiny, const std::string& dir) {
  const std::string image_dir = JoinPaths(dir, "images");
  CreateDirIfNotExists(image_dir);
  for (image_t id : tiny.reconstruction.ImageIds()) {
    Bitmap bmp;
    bmp.width = tiny.width;
    bmp.height = tiny.height;
    bmp.channels = 3;
    bmp.data.resize(static_cast<size_t>(tiny.width) * tiny.height * 3);
    for (size_t i = 0; i < bmp.data.size(); ++i)
      bmp.data[i] = static_cast<uint8_t>(std::lround(tiny.images[id - 1][i] * 255.f));
    WriteBitmap(JoinPaths(image_dir, tiny.reconstruction.GetImage(id).name), bmp);
  }
  WriteModel(JoinPaths(dir, "sparse"), tiny.reconstruction, ModelFormat::kText);
}

}  // namespace testing
}  // namespace salientgs
