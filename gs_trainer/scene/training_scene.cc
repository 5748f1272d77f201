#include "gs_trainer/scene/training_scene.h"

#include <algorithm>
#include <exception>
#include <functional>
#include <sstream>
#include <unordered_map>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {

RenderCamera WithPose(RenderCamera camera, const Rigid3d& cam_from_world) {
  const Eigen::Matrix<double, 3, 4> m = cam_from_world.ToMatrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) camera.cam_from_world[r * 4 + c] = static_cast<float>(m(r, c));
  return camera;
}

Rigid3d PoseOf(const RenderCamera& camera) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = camera.cam_from_world[r * 4 + c];
    t(r) = camera.cam_from_world[r * 4 + 3];
  }
  return Rigid3d(Eigen::Quaterniond(R).normalized(), t);
}

RenderCamera WithIntrinsics(RenderCamera camera, const PinholeIntrinsics& k) {
  camera.fx = static_cast<float>(k.fx);
  camera.fy = static_cast<float>(k.fy);
  camera.cx = static_cast<float>(k.cx);
  camera.cy = static_cast<float>(k.cy);
  return camera;
}

PinholeIntrinsics IntrinsicsOf(const RenderCamera& camera) {
  PinholeIntrinsics k;
  k.fx = camera.fx;
  k.fy = camera.fy;
  k.cx = camera.cx;
  k.cy = camera.cy;
  return k;
}

RenderCamera MakeRenderCamera(const Camera& camera, const Rigid3d& cam_from_world, int downscale) {
  if (!camera.IsPinhole()) {
    THROW_ERROR("camera " << camera.camera_id << " is " << camera.ModelName()
                          << "; gs_train needs undistorted PINHOLE or SIMPLE_PINHOLE cameras. Run "
                             "`colmap image_undistorter --image_path ... --input_path ... --output_path UNDIST` "
                             "and train on UNDIST/images with UNDIST/sparse");
  }
  RenderCamera rc = WithPose(RenderCamera(), cam_from_world);
  // COLMAP's continuous pixel coordinates (pixel i covers [i, i+1)) scale exactly by 1/downscale.
  const double f = downscale;
  rc.fx = static_cast<float>(camera.FocalLengthX() / f);
  rc.fy = static_cast<float>(camera.FocalLengthY() / f);
  rc.cx = static_cast<float>(camera.PrincipalPointX() / f);
  rc.cy = static_cast<float>(camera.PrincipalPointY() / f);
  rc.width = static_cast<int>(camera.width / downscale);
  rc.height = static_cast<int>(camera.height / downscale);
  return rc;
}

TrainingView MakeTrainingView(const Camera& camera, const Image& image, const Bitmap& bitmap,
                              const SceneLoadOptions& options) {
  if (bitmap.width != static_cast<int>(camera.width) || bitmap.height != static_cast<int>(camera.height)) {
    THROW_ERROR("image " << image.name << " is " << bitmap.width << "x" << bitmap.height << " but camera "
                         << camera.camera_id << " says " << camera.width << "x" << camera.height
                         << " (wrong image folder, or images resized after reconstruction?)");
  }
  TrainingView view;
  view.image_id = image.image_id;
  view.camera_id = image.camera_id;
  view.name = image.name;
  view.camera = MakeRenderCamera(camera, image.cam_from_world, options.downscale);
  const int W = view.camera.width, H = view.camera.height, f = options.downscale;
  THROW_CHECK_MSG(W >= 16 && H >= 16, "image " << image.name << " is too small (" << W << "x" << H
                                               << ") after --GsTrain.downscale " << f);
  view.rgb.assign(static_cast<size_t>(W) * H * 3, 0.f);
  const float inv_area = 1.f / (f * f);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      float acc[3] = {0, 0, 0};
      for (int dy = 0; dy < f; ++dy) {
        for (int dx = 0; dx < f; ++dx) {
          const int sx = x * f + dx, sy = y * f + dy;
          float rgb[3];
          float a = 1.f;
          if (bitmap.channels >= 3) {
            for (int c = 0; c < 3; ++c) rgb[c] = bitmap.At(sx, sy, c) / 255.f;
            if (bitmap.channels == 4) a = bitmap.At(sx, sy, 3) / 255.f;
          } else {
            rgb[0] = rgb[1] = rgb[2] = bitmap.At(sx, sy, 0) / 255.f;
            if (bitmap.channels == 2) a = bitmap.At(sx, sy, 1) / 255.f;
          }
          for (int c = 0; c < 3; ++c) acc[c] += a * rgb[c] + (1.f - a) * options.background[c];
        }
      }
      for (int c = 0; c < 3; ++c) view.rgb[(static_cast<size_t>(y) * W + x) * 3 + c] = acc[c] * inv_area;
    }
  }
  return view;
}

TrainingScene AssembleTrainingScene(const Reconstruction& reconstruction, std::vector<TrainingView> views,
                                    const SceneLoadOptions& options) {
  THROW_CHECK_MSG(!views.empty(), "the model has no registered images");
  std::sort(views.begin(), views.end(),
            [](const TrainingView& a, const TrainingView& b) { return a.name < b.name; });
  TrainingScene scene;
  std::unordered_map<point3D_t, int32_t> point_index;
  for (point3D_t id : reconstruction.Point3DIds()) {
    const Point3D& p = reconstruction.GetPoint3D(id);
    if (!p.xyz.allFinite()) continue;
    point_index.emplace(id, static_cast<int32_t>(scene.points.size()));
    scene.point_ids.push_back(id);
    scene.points.push_back(p.xyz);
    scene.colors.push_back(p.color.cast<float>() / 255.f);
  }
  // The SfM observations of each view, for the BA term of pose refinement.
  for (TrainingView& v : views) {
    v.observations.clear();
    if (!reconstruction.ExistsImage(v.image_id)) continue;
    const double f = options.downscale;
    for (const Point2D& p2 : reconstruction.GetImage(v.image_id).points2D) {
      if (!p2.HasPoint3D() || !p2.xy.allFinite()) continue;
      const auto it = point_index.find(p2.point3D_id);
      if (it == point_index.end()) continue;
      ReprojectionObservation o;
      o.x = static_cast<float>(p2.xy.x() / f);
      o.y = static_cast<float>(p2.xy.y() / f);
      o.point = it->second;
      v.observations.push_back(o);
    }
  }
  for (size_t i = 0; i < views.size(); ++i) {
    const bool is_test = options.eval && i % options.test_every == 0;
    (is_test ? scene.test : scene.train).push_back(std::move(views[i]));
  }
  THROW_CHECK_MSG(!scene.train.empty(), "no training images left after holding out every "
                                            << options.test_every << "th image");
  // Extent as 3DGS: training camera centres only.
  std::vector<Eigen::Vector3d> centers;
  for (const TrainingView& v : scene.train) {
    const Image& image = reconstruction.GetImage(v.image_id);
    centers.push_back(image.ProjectionCenter());
  }
  scene.center.setZero();
  for (const auto& c : centers) scene.center += c;
  scene.center /= static_cast<double>(centers.size());
  double max_dist = 0;
  for (const auto& c : centers) max_dist = std::max(max_dist, (c - scene.center).norm());
  scene.extent = 1.1 * max_dist;
  if (!(scene.extent > 1e-9)) {
    LOG(WARNING) << "All training cameras share one centre; using a scene extent of 1";
    scene.extent = 1.0;
  }
  return scene;
}

std::string SceneFingerprint(const TrainingScene& scene) {
  std::ostringstream s;
  s.precision(17);
  for (const auto* views : {&scene.train, &scene.test}) {
    for (const TrainingView& v : *views) {
      const RenderCamera& c = v.camera;
      s << v.name << ' ' << c.width << ' ' << c.height << ' ' << c.fx << ' ' << c.fy << ' ' << c.cx << ' ' << c.cy;
      for (float x : c.cam_from_world) s << ' ' << x;
      s << '\n';
    }
    s << "|\n";
  }
  s << scene.points.size();
  std::ostringstream hex;
  hex << std::hex << std::hash<std::string>{}(s.str()) << '-' << scene.train.size() << '-' << scene.test.size();
  return hex.str();
}

TrainingScene LoadTrainingScene(const Reconstruction& reconstruction, const std::string& image_path,
                                const SceneLoadOptions& options) {
  Timer timer;
  RequireDir(image_path, "--image_path");
  const std::vector<image_t>& ids = reconstruction.ImageIds();
  THROW_CHECK_MSG(!ids.empty(), "the input model has no registered images");
  for (image_t id : ids) {
    // Fail on a distorted camera before reading any image.
    const Image& image = reconstruction.GetImage(id);
    MakeRenderCamera(reconstruction.GetCamera(image.camera_id), image.cam_from_world, options.downscale);
  }
  std::vector<TrainingView> views(ids.size());
  std::vector<std::string> errors(ids.size());
#pragma omp parallel for schedule(dynamic)
  for (int64_t i = 0; i < static_cast<int64_t>(ids.size()); ++i) {
    try {
      const Image& image = reconstruction.GetImage(ids[i]);
      const std::string path = JoinPaths(image_path, image.name);
      if (!ExistsFile(path)) THROW_ERROR("image " << image.name << " is missing: " << path);
      views[i] = MakeTrainingView(reconstruction.GetCamera(image.camera_id), image, ReadBitmap(path), options);
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  }
  for (const std::string& e : errors)
    if (!e.empty()) THROW_ERROR(e);
  TrainingScene scene = AssembleTrainingScene(reconstruction, std::move(views), options);
  LOG(INFO) << "Loaded " << scene.train.size() << " training and " << scene.test.size() << " held-out views ("
            << scene.train[0].camera.width << "x" << scene.train[0].camera.height << "), "
            << scene.points.size() << " points, extent " << scene.extent << " in " << timer.ElapsedSeconds()
            << " s";
  return scene;
}

}  // namespace salientgs
