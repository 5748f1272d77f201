#include "colmap_ext/global_sfm/triangulation.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "colmap_ext/util/logging.h"

namespace salientgs {

bool TriangulationOptions::Check() const {
  CHECK_OPTION_GT(max_reprojection_error, 0.0);
  CHECK_OPTION_GE(min_triangulation_angle, 0.0);
  CHECK_OPTION_GE(num_refinement_iterations, 0);
  CHECK_OPTION_ENUM(camera_model);
  CHECK_OPTION_GE(negligible_distortion, 0.0);
  return true;
}

Camera GroupToCamera(const CameraGroup& group, const TriangulationOptions& options) {
  const double f = group.focal_length;
  // Fit p_d = p_u (1 + k1 r^2 + k2 r^4) in normalised camera coordinates to the
  // division model on a grid over the image (least squares, closed form).
  Eigen::Matrix2d A1 = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b1 = Eigen::Vector2d::Zero();
  double a_simple = 0, b_simple = 0, max_shift = 0;
  const int steps = 40;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> samples;
  for (int a = 0; a <= steps; ++a) {
    for (int b = 0; b <= steps; ++b) {
      const Eigen::Vector2d xy(group.width * a / double(steps), group.height * b / double(steps));
      const Eigen::Vector2d u = group.Undistort(xy);
      max_shift = std::max(max_shift, (u - xy).norm());
      const Eigen::Vector2d pu = (u - Eigen::Vector2d(group.cx, group.cy)) / f;
      const Eigen::Vector2d pd = (xy - Eigen::Vector2d(group.cx, group.cy)) / f;
      const double r2 = pu.squaredNorm();
      const Eigen::Vector2d d = pd - pu;
      const Eigen::Vector2d j1 = pu * r2, j2 = pu * r2 * r2;
      A1 << A1(0, 0) + j1.dot(j1), A1(0, 1) + j1.dot(j2), A1(1, 0) + j2.dot(j1), A1(1, 1) + j2.dot(j2);
      b1 += Eigen::Vector2d(j1.dot(d), j2.dot(d));
      a_simple += j1.dot(j1);
      b_simple += j1.dot(d);
    }
  }
  OutputCameraModel model = options.camera_model;
  if (model == OutputCameraModel::kAuto) {
    model = max_shift < options.negligible_distortion ? OutputCameraModel::kSimplePinhole
                                                      : OutputCameraModel::kSimpleRadial;
  }
  Camera camera;
  camera.camera_id = group.camera_id;
  camera.width = group.width;
  camera.height = group.height;
  camera.has_prior_focal_length = group.has_prior_focal_length;
  switch (model) {
    case OutputCameraModel::kSimplePinhole:
      camera.model_id = CameraModelId::kSimplePinhole;
      camera.params = {f, group.cx, group.cy};
      break;
    case OutputCameraModel::kSimpleRadial:
      camera.model_id = CameraModelId::kSimpleRadial;
      camera.params = {f, group.cx, group.cy, a_simple > 0 ? b_simple / a_simple : 0.0};
      break;
    case OutputCameraModel::kAuto:  // resolved above
    case OutputCameraModel::kRadial: {
      camera.model_id = CameraModelId::kRadial;
      const Eigen::Vector2d k =
          A1.determinant() > 1e-300 ? Eigen::Vector2d(A1.ldlt().solve(b1)) : Eigen::Vector2d::Zero();
      camera.params = {f, group.cx, group.cy, k(0), k(1)};
      break;
    }
  }
  return camera;
}

namespace {

struct TriangulatedTrack {
  bool valid = false;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  double error = 0;
  std::vector<int> kept;  // observation offsets within the track
};

struct Observation {
  Eigen::Matrix3d R;
  Eigen::Vector3d c;
  Eigen::Vector2d uv;  // normalised, undistorted
  Eigen::Vector2d xy;  // pixels
  const Camera* camera;
};

bool Midpoint(const std::vector<Observation>& obs, const std::vector<int>& use, Eigen::Vector3d* X) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int k : use) {
    const Eigen::Vector3d d = (obs[k].R.transpose() * obs[k].uv.homogeneous()).normalized();
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - d * d.transpose();
    A += P;
    b += P * obs[k].c;
  }
  Eigen::LDLT<Eigen::Matrix3d> ldlt(A + 1e-9 * Eigen::Matrix3d::Identity());
  *X = ldlt.solve(b);
  return X->allFinite();
}

// Gauss-Newton on the normalised reprojection error.
void Refine(const std::vector<Observation>& obs, const std::vector<int>& use, int iterations, Eigen::Vector3d* X) {
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int k : use) {
      const Eigen::Vector3d p = obs[k].R * (*X - obs[k].c);
      if (p(2) <= 1e-9) return;
      const Eigen::Vector2d r = p.hnormalized() - obs[k].uv;
      Eigen::Matrix<double, 2, 3> J;
      J << 1 / p(2), 0, -p(0) / (p(2) * p(2)), 0, 1 / p(2), -p(1) / (p(2) * p(2));
      const Eigen::Matrix<double, 2, 3> JR = J * obs[k].R;
      H += JR.transpose() * JR;
      g += JR.transpose() * r;
    }
    const Eigen::Vector3d step = (H + 1e-12 * Eigen::Matrix3d::Identity()).ldlt().solve(-g);
    if (!step.allFinite()) return;
    *X += step;
    if (step.norm() < 1e-12 * (1 + X->norm())) return;
  }
}

double MaxRayAngle(const std::vector<Observation>& obs, const std::vector<int>& use, const Eigen::Vector3d& X) {
  double min_cos = 1;
  for (size_t a = 0; a < use.size(); ++a) {
    const Eigen::Vector3d da = (X - obs[use[a]].c).normalized();
    for (size_t b = a + 1; b < use.size(); ++b) min_cos = std::min(min_cos, da.dot((X - obs[use[b]].c).normalized()));
  }
  return std::acos(std::clamp(min_cos, -1.0, 1.0));
}

TriangulatedTrack TriangulateTrack(const TriangulationOptions& options, std::vector<Observation>& obs) {
  TriangulatedTrack result;
  std::vector<int> use(obs.size());
  for (size_t k = 0; k < obs.size(); ++k) use[k] = static_cast<int>(k);
  while (use.size() >= 2) {
    Eigen::Vector3d X;
    if (!Midpoint(obs, use, &X)) return result;
    Refine(obs, use, options.num_refinement_iterations, &X);
    // Worst observation: behind the camera first, else largest pixel error.
    int worst = -1;
    double worst_error = -1, sum = 0;
    for (size_t q = 0; q < use.size(); ++q) {
      const Observation& o = obs[use[q]];
      const auto proj = o.camera->ProjectPoint(o.R * (X - o.c));
      const double e = proj ? (*proj - o.xy).norm() : std::numeric_limits<double>::infinity();
      sum += e;
      if (e > worst_error) {
        worst_error = e;
        worst = static_cast<int>(q);
      }
    }
    if (worst_error <= options.max_reprojection_error) {
      if (MaxRayAngle(obs, use, X) < options.min_triangulation_angle * M_PI / 180.0) return result;
      result.valid = true;
      result.xyz = X;
      result.error = sum / use.size();
      result.kept = use;
      return result;
    }
    use.erase(use.begin() + worst);
  }
  return result;
}

}  // namespace

Image ModelImage(const SfmImage& image, camera_t camera_id) {
  Image out;
  out.image_id = image.image_id;
  out.name = image.name;
  out.camera_id = camera_id;
  out.cam_from_world = Rigid3d(Eigen::Quaterniond(image.rotation).normalized(), -(image.rotation * image.center));
  out.points2D.resize(image.keypoints.size());
  for (size_t k = 0; k < image.keypoints.size(); ++k) out.points2D[k].xy = image.keypoints[k];
  return out;
}

Reconstruction BuildReconstruction(const TriangulationOptions& options, const ViewGraph& graph, const Tracks& tracks,
                                   TriangulationSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper triangulation options");
  TriangulationSummary local;
  TriangulationSummary& s = summary ? *summary : local;
  s = TriangulationSummary();
  Reconstruction reconstruction;
  std::vector<Camera> cameras(graph.groups.size());
  std::vector<char> group_used(graph.groups.size(), 0);
  for (const SfmImage& image : graph.images) {
    if (image.registered) group_used[image.group] = 1;
  }
  // Groups that share a DB camera id get fresh ids above the largest one.
  camera_t next_id = 1;
  for (const CameraGroup& g : graph.groups) next_id = std::max<camera_t>(next_id, g.camera_id + 1);
  std::vector<char> id_taken;
  for (size_t g = 0; g < graph.groups.size(); ++g) {
    cameras[g] = GroupToCamera(graph.groups[g], options);
    if (!group_used[g]) continue;
    if (reconstruction.ExistsCamera(cameras[g].camera_id)) cameras[g].camera_id = next_id++;
    reconstruction.AddCamera(cameras[g]);
  }
  for (const SfmImage& image : graph.images) {
    if (!image.registered) continue;
    reconstruction.AddImage(ModelImage(image, cameras[image.group].camera_id));
  }

  const int num_tracks = static_cast<int>(tracks.NumTracks());
  std::vector<TriangulatedTrack> results(num_tracks);
  std::vector<std::vector<int>> obs_idx(num_tracks);
#pragma omp parallel for schedule(dynamic, 64)
  for (int t = 0; t < num_tracks; ++t) {
    std::vector<Observation> obs;
    for (size_t o = tracks.offsets[t]; o < tracks.offsets[t + 1]; ++o) {
      const TrackObservation& to = tracks.observations[o];
      const SfmImage& image = graph.images[to.image_idx];
      if (!image.registered) continue;
      const Camera& camera = cameras[image.group];
      const Eigen::Vector2d xy = image.keypoints[to.keypoint_idx];
      obs.push_back({image.rotation, image.center, camera.CamFromImg(xy), xy, &camera});
      obs_idx[t].push_back(static_cast<int>(o));
    }
    if (obs.size() >= 2) results[t] = TriangulateTrack(options, obs);
  }
  double error_sum = 0;
  for (int t = 0; t < num_tracks; ++t) {
    if (obs_idx[t].size() >= 2) ++s.num_tracks;
    if (!results[t].valid) continue;
    Point3D point;
    point.xyz = results[t].xyz;
    point.color.setConstant(128);
    point.error = results[t].error;
    for (int k : results[t].kept) {
      const TrackObservation& to = tracks.observations[obs_idx[t][k]];
      point.track.push_back({graph.images[to.image_idx].image_id, static_cast<point2D_t>(to.keypoint_idx)});
    }
    s.num_observations += point.track.size();
    s.num_filtered_observations += obs_idx[t].size() - point.track.size();
    error_sum += results[t].error * point.track.size();
    const point3D_t id = reconstruction.AddPoint3D(std::move(point));
    reconstruction.LinkTrack(id);
    ++s.num_points;
  }
  s.mean_reprojection_error = s.num_observations > 0 ? error_sum / s.num_observations : 0;
  return reconstruction;
}

}  // namespace salientgs
