#include "colmap_ext/synthetic/synthetic_database.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <numeric>

#include "colmap_ext/synthetic/camera_placement.h"
#include "colmap_ext/synthetic/random.h"
#include "colmap_ext/synthetic/synthetic_descriptors.h"
#include "colmap_ext/synthetic/synthetic_pairs.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {
namespace {

// Stream tags keep the per-purpose random streams independent.
enum StreamTag : uint64_t { kTagScene = 1, kTagImage = 2, kTagPair = 3, kTagColor = 4 };

struct TrackEntry {
  uint32_t image_idx;
  uint32_t keypoint_idx;
};

// The image's true camera index (0 or 1).
int CameraIndexOf(const SyntheticDatabaseOptions& options, int image_idx) {
  return options.multi_camera ? image_idx % 2 : 0;
}

std::vector<SyntheticObservation> ObserveImage(const SyntheticDatabaseOptions& options, const Camera& camera,
                                      const Rigid3d& cam_from_world,
                                      const std::vector<Eigen::Vector3d>& points, int image_idx) {
  std::mt19937_64 rng = RandomSubStream(options.seed, kTagImage, image_idx);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Matrix3d K = camera.CalibrationMatrix();
  std::vector<SyntheticObservation> observations;
  for (size_t p = 0; p < points.size(); ++p) {
    // The keep draw comes first and always, so that the (costlier) noise is
    // drawn only for kept observations; the stream stays deterministic.
    if (uniform(rng) >= options.keep_probability) continue;
    const Eigen::Vector3d x = cam_from_world * points[p];
    if (x.z() <= 0.1) continue;
    const Eigen::Vector2d n(options.pixel_noise * noise(rng), options.pixel_noise * noise(rng));
    const Eigen::Vector2d uv = x.hnormalized();
    const Eigen::Vector2d xy = camera.ImgFromCam(uv) + n;
    if (xy.x() <= 0 || xy.x() >= options.width || xy.y() <= 0 || xy.y() >= options.height) continue;
    SyntheticObservation obs;
    obs.point_idx = static_cast<uint32_t>(p);
    obs.keypoint = xy;
    // The python used pinhole + the same noise; undistorting the noisy keypoint
    // is what a consumer of the database can reproduce.
    obs.undistorted = K * camera.CamFromImg(xy).homogeneous();
    obs.noise = n.norm();
    observations.push_back(obs);
  }
  return observations;
}

std::string ImageName(const SyntheticDatabaseOptions& options, int image_idx) {
  char name[32];
  std::snprintf(name, sizeof(name), "img_%04d.jpg", image_idx);
  if (!options.multi_camera) return name;
  return std::string(image_idx % 2 ? "b/" : "a/") + name;
}

}  // namespace

bool SyntheticDatabaseOptions::Check() const {
  CHECK_OPTION_GE(num_images, 2);
  CHECK_OPTION_GE(num_points, 1);
  CHECK_OPTION_IMPL(keep_probability > 0 && keep_probability <= 1, "keep_probability",
                    keep_probability << " must be in (0, 1]");
  CHECK_OPTION_GE(pixel_noise, 0.0);
  CHECK_OPTION_GT(width, 0);
  CHECK_OPTION_GT(height, 0);
  CHECK_OPTION_GT(focal_length, 0.0);
  CHECK_OPTION_GT(second_focal_length, 0.0);
  CHECK_OPTION_IMPL(epipolar_outlier_fraction >= 0 && epipolar_outlier_fraction <= 1,
                    "epipolar_outlier_fraction", epipolar_outlier_fraction << " must be in [0, 1]");
  CHECK_OPTION_IMPL(random_outlier_fraction >= 0 && random_outlier_fraction <= 1,
                    "random_outlier_fraction", random_outlier_fraction << " must be in [0, 1]");
  CHECK_OPTION_GT(epipolar_outlier_max_distance, 0.0);
  CHECK_OPTION_GE(min_num_matches, 1);
  CHECK_OPTION_GE(max_num_neighbors, 0);
  CHECK_OPTION_GT(ring_radius, 0.0);
  CHECK_OPTION_GE(ring_height_noise, 0.0);
  CHECK_OPTION_GE(target_noise, 0.0);
  CHECK_OPTION_GT(point_box_half_size, 0.0);
  // Keep every camera outside the point cloud so that all of them see it.
  CHECK_OPTION_IMPL(ring_radius > point_box_half_size * std::sqrt(2.0), "ring_radius",
                    ring_radius << " must exceed the box diagonal half-size "
                                << point_box_half_size * std::sqrt(2.0));
  return true;
}

size_t SyntheticDatabase::NumMatches() const {
  size_t n = 0;
  for (const auto& p : pairs) n += p.geometry.inlier_matches.size();
  return n;
}

size_t SyntheticDatabase::NumOutliers() const {
  size_t n = 0;
  for (const auto& p : pairs) n += std::count(p.is_outlier.begin(), p.is_outlier.end(), 1);
  return n;
}

double SyntheticDatabase::MeanKeypointsPerImage() const {
  if (keypoints.empty()) return 0;
  size_t n = 0;
  for (const auto& k : keypoints) n += k.size();
  return static_cast<double>(n) / keypoints.size();
}

SyntheticDatabase SynthesizeDatabase(const SyntheticDatabaseOptions& options) {
  THROW_CHECK_MSG(options.Check(), "invalid SyntheticDatabase options (see the log)");
  Timer timer;
  const int n_img = options.num_images;
  std::mt19937_64 rng = RandomSubStream(options.seed, kTagScene, 0);
  std::uniform_real_distribution<double> box(-options.point_box_half_size, options.point_box_half_size);
  std::normal_distribution<double> normal(0.0, 1.0);

  std::vector<Eigen::Vector3d> points(options.num_points);
  for (auto& p : points) p = Eigen::Vector3d(box(rng), box(rng), box(rng));
  std::vector<Rigid3d> poses(n_img);
  for (int i = 0; i < n_img; ++i) {
    const double angle = 2 * M_PI * i / n_img;
    const Eigen::Vector3d center(options.ring_radius * std::cos(angle), options.ring_radius * std::sin(angle),
                                 options.ring_height_amplitude * std::sin(3 * angle) +
                                     options.ring_height_noise * normal(rng));
    const Eigen::Vector3d target = options.target_noise * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    poses[i] = LookAt(center, target);
  }

  SyntheticDatabase scene;
  scene.write_raw_matches = options.write_raw_matches;
  // True cameras (ground truth) and the database's view of them.
  const int n_cam = options.multi_camera ? 2 : 1;
  std::vector<Camera> true_cameras;
  for (int c = 0; c < n_cam; ++c) {
    const double f = c == 0 ? options.focal_length : options.second_focal_length;
    Camera cam = Camera::Create(c + 1, CameraModelId::kSimpleRadial, f, options.width, options.height);
    cam.params[3] = c == 0 ? options.k1 : options.second_k1;
    cam.has_prior_focal_length = options.prior_focal_length;
    true_cameras.push_back(cam);
    Camera db_cam = Camera::Create(c + 1, CameraModelId::kSimpleRadial,
                                   options.prior_focal_length ? f : 1.2 * std::max(options.width, options.height),
                                   options.width, options.height);
    db_cam.has_prior_focal_length = options.prior_focal_length;
    scene.cameras.push_back(db_cam);
  }

  // SyntheticObservations per image (independent streams: parallel and deterministic).
  std::vector<std::vector<SyntheticObservation>> observations(n_img);
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < n_img; ++i) {
    observations[i] = ObserveImage(options, true_cameras[CameraIndexOf(options, i)], poses[i], points, i);
  }
  const double seconds_observe = timer.ElapsedSeconds();
  std::vector<std::vector<TrackEntry>> tracks(points.size());
  for (int i = 0; i < n_img; ++i) {
    for (size_t k = 0; k < observations[i].size(); ++k) {
      tracks[observations[i][k].point_idx].push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(k)});
    }
  }

  const bool calibrated = options.pair_config == SyntheticPairConfig::kCalibrated ||
                          (options.pair_config == SyntheticPairConfig::kAuto && options.prior_focal_length);
  std::vector<std::vector<uint32_t>> allowed;
  if (options.max_num_neighbors > 0) allowed = NearestCameraPairs(poses, options.max_num_neighbors);

  // Matches of pair (i, j > i) = common points, gathered from image i's view of the tracks.
  std::vector<std::vector<SyntheticVerifiedPair>> pairs_of(n_img);
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < n_img; ++i) {
    std::vector<FeatureMatches> buckets(n_img);
    // Gather only the pairs that can be kept (with k neighbours most are not).
    std::vector<char> wanted(n_img, allowed.empty() ? 1 : 0);
    if (!allowed.empty()) {
      for (const uint32_t j : allowed[i]) wanted[j] = 1;
    }
    for (size_t k = 0; k < observations[i].size(); ++k) {
      for (const TrackEntry& e : tracks[observations[i][k].point_idx]) {
        if (e.image_idx > static_cast<uint32_t>(i) && wanted[e.image_idx]) {
          buckets[e.image_idx].push_back({static_cast<point2D_t>(k), e.keypoint_idx});
        }
      }
    }
    for (int j = i + 1; j < n_img; ++j) {
      if (static_cast<int>(buckets[j].size()) < options.min_num_matches) continue;
      SyntheticVerifiedPair pair;
      pair.image_id1 = i + 1;
      pair.image_id2 = j + 1;
      TwoViewGeometry& g = pair.geometry;
      g.inlier_matches = std::move(buckets[j]);
      const Camera& c1 = true_cameras[CameraIndexOf(options, i)];
      const Camera& c2 = true_cameras[CameraIndexOf(options, j)];
      g.F = FundamentalFromPoses(c1.CalibrationMatrix(), poses[i], c2.CalibrationMatrix(), poses[j]);
      g.config = calibrated ? TwoViewGeometryConfig::kCalibrated : TwoViewGeometryConfig::kUncalibrated;
      if (calibrated) g.E = EssentialFromPoses(poses[i], poses[j]);
      if (options.write_relative_pose) {
        const Rigid3d cam2_from_cam1 = poses[j] * poses[i].Inverse();
        g.qvec = QvecFromQuaternion(cam2_from_cam1.rotation);
        g.tvec = cam2_from_cam1.translation.normalized();
      }
      std::mt19937_64 pair_rng = RandomSubStream(options.seed, kTagPair, static_cast<uint64_t>(i) * n_img + j);
      InjectOutliers(options, g.F, observations[i], observations[j], &pair_rng, &pair);
      pairs_of[i].push_back(std::move(pair));
    }
  }
  for (auto& p : pairs_of) {
    for (auto& pair : p) scene.pairs.push_back(std::move(pair));
  }

  const double seconds_pairs = timer.ElapsedSeconds();

  // Database images and keypoints; ground-truth model.
  for (const Camera& cam : true_cameras) scene.ground_truth.AddCamera(cam);
  scene.keypoints.resize(n_img);
  for (int i = 0; i < n_img; ++i) {
    Image image;
    image.image_id = i + 1;
    image.name = ImageName(options, i);
    image.camera_id = CameraIndexOf(options, i) + 1;
    scene.images.push_back(image);
    image.cam_from_world = poses[i];
    for (const SyntheticObservation& obs : observations[i]) {
      FeatureKeypoint kp;
      kp.x = static_cast<float>(obs.keypoint.x());
      kp.y = static_cast<float>(obs.keypoint.y());
      scene.keypoints[i].push_back(kp);
      Point2D p2;
      p2.xy = Eigen::Vector2d(kp.x, kp.y);
      image.points2D.push_back(p2);
    }
    scene.ground_truth.AddImage(std::move(image));
  }
  for (size_t p = 0; p < points.size(); ++p) {
    if (tracks[p].size() < 2) continue;
    Point3D point;
    point.xyz = points[p];
    std::mt19937_64 color_rng = RandomSubStream(options.seed, kTagColor, p);
    std::uniform_int_distribution<int> channel(0, 255);
    for (int c = 0; c < 3; ++c) point.color(c) = static_cast<uint8_t>(channel(color_rng));
    double noise_sum = 0;
    for (const TrackEntry& e : tracks[p]) {
      point.track.push_back({e.image_idx + 1, e.keypoint_idx});
      noise_sum += observations[e.image_idx][e.keypoint_idx].noise;
    }
    point.error = noise_sum / tracks[p].size();
    const point3D_t id = scene.ground_truth.AddPoint3D(std::move(point), p + 1);
    scene.ground_truth.LinkTrack(id);
  }
  if (options.write_descriptors) {
    std::vector<std::vector<uint32_t>> point_of_keypoint(n_img);
    for (int i = 0; i < n_img; ++i) {
      for (const SyntheticObservation& obs : observations[i]) point_of_keypoint[i].push_back(obs.point_idx);
    }
    scene.descriptors = SynthesizeDescriptors(options.seed, points.size(), point_of_keypoint);
  }
  LOG(INFO) << "Synthesized database scene: " << n_img << " images, " << scene.ground_truth.NumPoints3D()
            << " points (>= 2 views), " << scene.pairs.size() << " pairs, " << scene.NumMatches()
            << " matches (" << scene.NumOutliers() << " injected outliers), " << std::fixed
            << std::setprecision(2) << "projection " << seconds_observe << " s, pairs "
            << seconds_pairs - seconds_observe << " s, ground truth " << timer.ElapsedSeconds() - seconds_pairs
            << " s, "
            << std::setprecision(1) << scene.MeanKeypointsPerImage() << " keypoints/image, in "
            << FormatDuration(timer.ElapsedSeconds());
  return scene;
}

}  // namespace salientgs
