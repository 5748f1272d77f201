#include "colmap_ext/synthetic/synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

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

// The grid path's field: the camera grid plus grid_margin (twice that ahead of the cameras,
// which face +y), as [lower, upper] in xy.
struct GridLayout {
  int columns = 0, rows = 0;
  Eigen::Vector2d lower, upper;
};

GridLayout ComputeGridLayout(const SyntheticSceneOptions& options) {
  GridLayout layout;
  layout.columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(options.num_views))));
  layout.rows = (options.num_views + layout.columns - 1) / layout.columns;
  const Eigen::Vector2d half(0.5 * (layout.columns - 1) * options.grid_spacing,
                             0.5 * (layout.rows - 1) * options.grid_spacing);
  layout.lower = -half - Eigen::Vector2d::Constant(options.grid_margin);
  layout.upper = half + Eigen::Vector2d(options.grid_margin, 2 * options.grid_margin);
  return layout;
}

// A random position from `draw` that keeps `radius` clear of the objects placed so far.
using PositionDraw = std::function<Eigen::Vector2d(std::mt19937_64*)>;

Eigen::Vector2d PlaceObject(const SyntheticSceneOptions& options, double radius, const PositionDraw& draw,
                            std::vector<Footprint>* placed, std::mt19937_64* rng) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const Eigen::Vector2d c = draw(rng);
    bool free = true;
    for (const Footprint& f : *placed) free = free && (c - f.center).norm() > f.radius + radius + 0.15;
    if (!free) continue;
    placed->push_back({c, radius});
    return c;
  }
  if (options.camera_path == SyntheticCameraPath::kGrid) {
    THROW_ERROR("SyntheticScene: cannot place the objects of grid_object_density " << options.grid_object_density
                                                                                   << " without overlap; use a lower density");
  }
  THROW_ERROR("SyntheticScene: cannot place " << options.num_boxes << " boxes and " << options.num_cylinders
                                              << " cylinders without overlap within object_area_radius "
                                              << options.object_area_radius << "; use fewer or a larger radius");
}

void AddObjects(const SyntheticSceneOptions& options, SceneGeometry* geometry) {
  std::mt19937_64 rng = RandomSubStream(options.seed, kTagObjects, 0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const uint32_t seed = static_cast<uint32_t>(options.seed);
  int num_boxes = options.num_boxes, num_cylinders = options.num_cylinders;
  PositionDraw draw;
  if (options.camera_path == SyntheticCameraPath::kGrid) {
    const GridLayout layout = ComputeGridLayout(options);
    const Eigen::Vector2d size = layout.upper - layout.lower;
    geometry->AddRectangle(Eigen::Vector3d(layout.lower.x(), layout.lower.y(), 0), Eigen::Vector3d(size.x(), 0, 0),
                           Eigen::Vector3d(0, size.y(), 0), HashCombine(seed, 1));
    const int num_objects = static_cast<int>(std::lround(options.grid_object_density * size.x() * size.y()));
    num_cylinders = num_objects / 4;
    num_boxes = num_objects - num_cylinders;
    draw = [layout, size](std::mt19937_64* r) {
      std::uniform_real_distribution<double> v(0.0, 1.0);
      const double a = v(*r);
      return Eigen::Vector2d(layout.lower.x() + a * size.x(), layout.lower.y() + v(*r) * size.y());
    };
  } else {
    geometry->AddGroundPlane(options.ground_half_extent, HashCombine(seed, 1));
    const double radius = options.object_area_radius;
    draw = [radius](std::mt19937_64* r) {
      std::uniform_real_distribution<double> v(0.0, 1.0);
      const double rho = radius * std::sqrt(v(*r)), angle = 2 * M_PI * v(*r);
      return Eigen::Vector2d(rho * std::cos(angle), rho * std::sin(angle));
    };
  }
  std::vector<Footprint> placed;
  for (int b = 0; b < num_boxes; ++b) {
    // Tall enough that the matches are not dominated by the ground plane
    // (else COLMAP labels most pairs PLANAR_OR_PANORAMIC).
    const Eigen::Vector3d half(0.2 + 0.3 * u(rng), 0.2 + 0.3 * u(rng), 0.3 + 0.5 * u(rng));
    const double yaw = M_PI * u(rng);
    const Eigen::Vector2d c = PlaceObject(options, half.head<2>().norm(), draw, &placed, &rng);
    geometry->AddBox(c, half, yaw, HashCombine(seed, 1000 + b));
  }
  for (int k = 0; k < num_cylinders; ++k) {
    const double radius = 0.2 + 0.15 * u(rng), height = 0.8 + 1.0 * u(rng);
    const Eigen::Vector2d c = PlaceObject(options, radius, draw, &placed, &rng);
    geometry->AddCylinder(c, radius, height, HashCombine(seed, 2000 + k));
  }
  geometry->BuildObjectGrid();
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

std::vector<Rigid3d> GridPoses(const SyntheticSceneOptions& options) {
  std::mt19937_64 rng = RandomSubStream(options.seed, kTagCameras, 0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const GridLayout layout = ComputeGridLayout(options);
  const double jitter = options.grid_angle_jitter_degrees * M_PI / 180.0;
  std::vector<Rigid3d> poses;
  for (int i = 0; i < options.num_views; ++i) {
    const int row = i / layout.columns, k = i % layout.columns;
    const int column = row % 2 == 0 ? k : layout.columns - 1 - k;  // serpentine
    const double x = (column - 0.5 * (layout.columns - 1)) * options.grid_spacing;
    const double y = (row - 0.5 * (layout.rows - 1)) * options.grid_spacing;
    const double z = options.camera_height + options.height_variation * std::sin(0.7 * x + 0.3) * std::cos(0.5 * y);
    const double yaw = 0.5 * M_PI + jitter * u(rng);
    const double pitch = options.grid_pitch_degrees * M_PI / 180.0 + jitter * u(rng);
    const Eigen::Vector3d center(x, y, z);
    const Eigen::Vector3d forward(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch));
    poses.push_back(LookAt(center, center + forward));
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
  CHECK_OPTION_GT(grid_spacing, 0.0);
  CHECK_OPTION_IMPL(grid_pitch_degrees > 0 && grid_pitch_degrees < 90, "grid_pitch_degrees",
                    grid_pitch_degrees << " must be in (0, 90)");
  CHECK_OPTION_GE(grid_angle_jitter_degrees, 0.0);
  CHECK_OPTION_LT(grid_angle_jitter_degrees, grid_pitch_degrees);
  CHECK_OPTION_GE(grid_object_density, 0.0);
  CHECK_OPTION_LE(grid_object_density, 1.0);
  CHECK_OPTION_GE(grid_margin, 0.0);
  CHECK_OPTION_GT(camera_height, 0.0);
  CHECK_OPTION_GE(height_variation, 0.0);
  CHECK_OPTION_LT(height_variation, camera_height);
  CHECK_OPTION_GE(look_at_jitter, 0.0);
  CHECK_OPTION_GT(ground_half_extent, object_area_radius);
  CHECK_OPTION_GE(num_boxes, 0);
  CHECK_OPTION_GE(num_cylinders, 0);
  CHECK_OPTION_GT(object_area_radius, 0.0);
  CHECK_OPTION_GE(num_points, 0);
  CHECK_OPTION_ENUM(image_format);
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
  const std::vector<Rigid3d> poses =
      options.camera_path == SyntheticCameraPath::kGrid ? GridPoses(options) : RingPoses(options);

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
  const int digits = std::max(3, static_cast<int>(std::to_string(n_views - 1).size()));
  for (int v = 0; v < n_views; ++v) {
    std::string number = std::to_string(v);
    number.insert(0, digits - static_cast<int>(number.size()), '0');
    const std::string name = "view_" + number + "." + EnumToName(options.image_format);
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
