#include "colmap_ext/synthetic/synthetic_scene.h"

#include <cmath>
#include <cstdio>

#include "colmap_ext/synthetic/camera_placement.h"
#include "colmap_ext/synthetic/random.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {
namespace {

enum StreamTag : uint64_t { kTagObjects = 21, kTagCameras = 22, kTagPoints = 23 };

struct Footprint {
  Eigen::Vector2d center;
  double radius;
};

// A random position in the object disc that keeps `radius` clear of the others.
Eigen::Vector2d PlaceObject(const SyntheticSceneOptions& options, double radius,
                            std::vector<Footprint>* placed, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double rho = options.object_area_radius * std::sqrt(u(*rng)), angle = 2 * M_PI * u(*rng);
    const Eigen::Vector2d c(rho * std::cos(angle), rho * std::sin(angle));
    bool free = true;
    for (const Footprint& f : *placed) free = free && (c - f.center).norm() > f.radius + radius + 0.15;
    if (!free) continue;
    placed->push_back({c, radius});
    return c;
  }
  THROW_ERROR("SyntheticScene: cannot place " << options.num_boxes << " boxes and " << options.num_cylinders
                                              << " cylinders without overlap within object_area_radius "
                                              << options.object_area_radius << "; use fewer or a larger radius");
}

void AddObjects(const SyntheticSceneOptions& options, SceneGeometry* geometry) {
  std::mt19937_64 rng = RandomSubStream(options.seed, kTagObjects, 0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const uint32_t seed = static_cast<uint32_t>(options.seed);
  geometry->AddGroundPlane(options.ground_half_extent, HashCombine(seed, 1));
  std::vector<Footprint> placed;
  for (int b = 0; b < options.num_boxes; ++b) {
    // Tall enough that the matches are not dominated by the ground plane
    // (else COLMAP labels most pairs PLANAR_OR_PANORAMIC).
    const Eigen::Vector3d half(0.2 + 0.3 * u(rng), 0.2 + 0.3 * u(rng), 0.3 + 0.5 * u(rng));
    const double yaw = M_PI * u(rng);
    const Eigen::Vector2d c = PlaceObject(options, half.head<2>().norm(), &placed, &rng);
    geometry->AddBox(c, half, yaw, HashCombine(seed, 1000 + b));
  }
  for (int k = 0; k < options.num_cylinders; ++k) {
    const double radius = 0.2 + 0.15 * u(rng), height = 0.8 + 1.0 * u(rng);
    const Eigen::Vector2d c = PlaceObject(options, radius, &placed, &rng);
    geometry->AddCylinder(c, radius, height, HashCombine(seed, 2000 + k));
  }
}

std::vector<Rigid3d> RingPoses(const SyntheticSceneOptions& options) {
  std::mt19937_64 rng = RandomSubStream(options.seed, kTagCameras, 0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const bool full_ring = options.arc_degrees >= 360.0 - 1e-9;
  const int steps = full_ring ? options.num_views : std::max(1, options.num_views - 1);
  const double arc = options.arc_degrees * M_PI / 180.0;
  std::vector<Rigid3d> poses;
  for (int i = 0; i < options.num_views; ++i) {
    const double angle = arc * i / steps;
    const Eigen::Vector3d center(options.ring_radius * std::cos(angle), options.ring_radius * std::sin(angle),
                                 options.camera_height + options.height_variation * std::sin(2 * angle + 0.7));
    Eigen::Vector3d jitter;
    do {
      jitter = Eigen::Vector3d(u(rng), u(rng), u(rng));
    } while (jitter.squaredNorm() > 1);
    const Eigen::Vector3d target = Eigen::Vector3d(0, 0, options.look_at_height) + options.look_at_jitter * jitter;
    poses.push_back(LookAt(center, target));
  }
  return poses;
}

// True when `point` is the first surface hit on the ray from the camera centre.
bool IsVisible(const SceneGeometry& geometry, const Eigen::Vector3d& center, const Eigen::Vector3d& point,
               const Eigen::Vector3d& normal) {
  const Eigen::Vector3d to_point = point - center;
  const double distance = to_point.norm();
  if (normal.dot(-to_point) <= 0) return false;  // seen from behind
  const auto hit = geometry.Intersect(center, to_point / distance);
  return hit && std::abs(hit->t - distance) < 1e-7 * std::max(1.0, distance);
}

}  // namespace

bool SyntheticSceneOptions::Check() const {
  CHECK_OPTION_GE(num_views, 2);
  CHECK_OPTION_GE(width, 8);
  CHECK_OPTION_GE(height, 8);
  CHECK_OPTION_IMPL(horizontal_fov_degrees > 1 && horizontal_fov_degrees < 170, "horizontal_fov_degrees",
                    horizontal_fov_degrees << " must be in (1, 170)");
  CHECK_OPTION_IMPL(arc_degrees > 0 && arc_degrees <= 360, "arc_degrees", arc_degrees << " must be in (0, 360]");
  CHECK_OPTION_GT(ring_radius, object_area_radius);
  CHECK_OPTION_GT(camera_height, 0.0);
  CHECK_OPTION_GE(height_variation, 0.0);
  CHECK_OPTION_LT(height_variation, camera_height);
  CHECK_OPTION_GE(look_at_jitter, 0.0);
  CHECK_OPTION_GT(ground_half_extent, object_area_radius);
  CHECK_OPTION_GE(num_boxes, 0);
  CHECK_OPTION_GE(num_cylinders, 0);
  CHECK_OPTION_GT(object_area_radius, 0.0);
  CHECK_OPTION_GE(num_points, 0);
  CHECK_OPTION_IMPL(image_format == "png" || image_format == "jpg", "image_format",
                    image_format << " must be png or jpg");
  CHECK_OPTION_IMPL(jpeg_quality >= 1 && jpeg_quality <= 100, "jpeg_quality",
                    jpeg_quality << " must be in [1, 100]");
  return render.Check();
}

SyntheticScene SynthesizeSceneLayout(const SyntheticSceneOptions& options) {
  THROW_CHECK_MSG(options.Check(), "invalid SyntheticScene options (see the log)");
  SyntheticScene scene;
  AddObjects(options, &scene.geometry);

  const double focal = 0.5 * options.width / std::tan(0.5 * options.horizontal_fov_degrees * M_PI / 180.0);
  Camera camera = Camera::Create(1, CameraModelId::kPinhole, focal, options.width, options.height);
  camera.has_prior_focal_length = true;
  const std::vector<Rigid3d> poses = RingPoses(options);

  // Ground-truth points and, per point, the views that see it.
  std::mt19937_64 rng = RandomSubStream(options.seed, kTagPoints, 0);
  const std::vector<SurfaceSample> samples = scene.geometry.SampleSurface(options.num_points, &rng);
  const int n_views = options.num_views;
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> seen_by(samples.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (int p = 0; p < static_cast<int>(samples.size()); ++p) {
    for (int v = 0; v < n_views; ++v) {
      const auto xy = camera.ProjectPoint(poses[v] * samples[p].point);
      if (!xy || xy->x() < 0 || xy->y() < 0 || xy->x() >= options.width || xy->y() >= options.height) continue;
      if (!IsVisible(scene.geometry, poses[v].Center(), samples[p].point, samples[p].normal)) continue;
      seen_by[p].emplace_back(v, *xy);
    }
  }

  Reconstruction& gt = scene.ground_truth;
  gt.AddCamera(camera);
  std::vector<Image> images(n_views);
  for (int v = 0; v < n_views; ++v) {
    char name[32];
    std::snprintf(name, sizeof(name), "view_%03d.%s", v, options.image_format.c_str());
    images[v].image_id = v + 1;
    images[v].name = name;
    images[v].camera_id = camera.camera_id;
    images[v].cam_from_world = poses[v];
  }
  std::vector<Point3D> points;
  for (size_t p = 0; p < samples.size(); ++p) {
    if (seen_by[p].size() < 2) continue;
    const point3D_t id = points.size() + 1;
    Point3D point;
    point.xyz = samples[p].point;
    const Eigen::Vector3d color = SurfaceColor(samples[p], options.render.texture);
    for (int c = 0; c < 3; ++c) point.color(c) = static_cast<uint8_t>(std::lround(255.0 * color(c)));
    point.error = 0.0;  // exact projections
    for (const auto& [v, xy] : seen_by[p]) {
      Point2D p2;
      p2.xy = xy;
      p2.point3D_id = id;
      point.track.push_back({static_cast<image_t>(v + 1), static_cast<point2D_t>(images[v].points2D.size())});
      images[v].points2D.push_back(p2);
    }
    points.push_back(std::move(point));
  }
  for (Image& image : images) gt.AddImage(std::move(image));
  for (size_t k = 0; k < points.size(); ++k) gt.AddPoint3D(std::move(points[k]), k + 1);

  for (int v = 0; v < n_views; ++v) {
    SyntheticView view;
    view.name = gt.GetImage(v + 1).name;
    view.width = options.width;
    view.height = options.height;
    scene.views.push_back(std::move(view));
  }
  return scene;
}

SyntheticScene SynthesizeScene(const SyntheticSceneOptions& options) {
  Timer timer;
  SyntheticScene scene = SynthesizeSceneLayout(options);
  const Camera& camera = scene.ground_truth.GetCamera(1);
  ProgressBar progress("rendering", options.num_views, "views");
  for (int v = 0; v < options.num_views; ++v) {
    scene.views[v].rgb =
        RenderView(scene.geometry, camera, scene.ground_truth.GetImage(v + 1).cam_from_world, options.render);
    progress.Update(v + 1);
  }
  progress.Finish();
  LOG(INFO) << "Synthesized scene: " << options.num_views << " views " << options.width << "x" << options.height
            << ", " << scene.ground_truth.NumPoints3D() << " ground-truth points, in "
            << FormatDuration(timer.ElapsedSeconds());
  return scene;
}

}  // namespace salientgs
