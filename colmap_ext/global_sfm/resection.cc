#include "colmap_ext/global_sfm/resection.h"

#include <algorithm>
#include <map>
#include <optional>
#include <tuple>
#include <utility>

#include "colmap_ext/global_sfm/absolute_pose.h"
#include "colmap_ext/global_sfm/triangulation.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

// Messages name the --FirstOrderMapper flags (min_num_inliers alone would read as the reader's).
bool ResectionOptions::Check() const {
  CHECK_OPTION_IMPL(min_num_inliers >= 4, "resection_min_num_inliers", min_num_inliers << " must be >= 4");
  CHECK_OPTION_IMPL(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0, "resection_min_inlier_ratio",
                    min_inlier_ratio << " must be in [0, 1]");
  CHECK_OPTION_IMPL(max_error > 0.0, "resection_max_error", max_error << " must be > 0");
  CHECK_OPTION_IMPL(refinement_loss_scale >= 0.0, "ResectionOptions::refinement_loss_scale",
                    refinement_loss_scale << " must be >= 0");
  // Library-only fields (no flag): named as in ResectionOptions.
  CHECK_OPTION_IMPL(max_observation_error > 0.0, "ResectionOptions::max_observation_error",
                    max_observation_error << " must be > 0");
  CHECK_OPTION_IMPL(max_num_trials >= 1, "ResectionOptions::max_num_trials", max_num_trials << " must be >= 1");
  CHECK_OPTION_IMPL(max_num_rounds >= 1, "ResectionOptions::max_num_rounds", max_num_rounds << " must be >= 1");
  return true;
}

namespace {

struct Correspondence {
  point2D_t keypoint_idx;
  point3D_t point3D_id;
  bool operator<(const Correspondence& o) const {
    return std::tie(keypoint_idx, point3D_id) < std::tie(o.keypoint_idx, o.point3D_id);
  }
  bool operator==(const Correspondence& o) const {
    return keypoint_idx == o.keypoint_idx && point3D_id == o.point3D_id;
  }
};

// The 2D-3D correspondences of image i: its matches to keypoints of registered
// images that observe a point (each (keypoint, point) once).
std::vector<Correspondence> CollectCorrespondences(const ViewGraph& graph, const std::vector<int>& pairs_of_image,
                                                   int i, const Reconstruction& reconstruction) {
  std::vector<Correspondence> result;
  for (int p : pairs_of_image) {
    const ImagePair& pair = graph.pairs[p];
    const bool first = pair.image_idx1 == i;
    const SfmImage& other = graph.images[first ? pair.image_idx2 : pair.image_idx1];
    if (!other.registered || !reconstruction.ExistsImage(other.image_id)) continue;
    const Image& registered = reconstruction.GetImage(other.image_id);
    for (const Eigen::Vector2i& m : pair.matches) {
      const int own = first ? m(0) : m(1);
      const int theirs = first ? m(1) : m(0);
      if (theirs < 0 || theirs >= static_cast<int>(registered.points2D.size())) continue;
      const Point2D& point2D = registered.points2D[theirs];
      if (point2D.HasPoint3D()) result.push_back({static_cast<point2D_t>(own), point2D.point3D_id});
    }
  }
  std::sort(result.begin(), result.end());
  result.erase(std::unique(result.begin(), result.end()), result.end());
  return result;
}

}  // namespace

void RegisterLeftOverImages(const ResectionOptions& options, ViewGraph* graph_ptr, Reconstruction* reconstruction,
                            ResectionSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper resection options");
  ResectionSummary local;
  ResectionSummary& s = summary ? *summary : local;
  s = ResectionSummary();
  ViewGraph& graph = *graph_ptr;
  const int n = static_cast<int>(graph.images.size());
  std::vector<std::vector<int>> pairs_of_image(n);
  for (int p = 0; p < static_cast<int>(graph.pairs.size()); ++p) {
    pairs_of_image[graph.pairs[p].image_idx1].push_back(p);
    pairs_of_image[graph.pairs[p].image_idx2].push_back(p);
  }
  // A group's camera as written (BuildReconstruction may renumber groups).
  std::map<int, camera_t> camera_of_group;
  for (const SfmImage& image : graph.images) {
    if (image.registered && reconstruction->ExistsImage(image.image_id)) {
      camera_of_group.emplace(image.group, reconstruction->GetImage(image.image_id).camera_id);
    }
  }
  std::vector<char> candidate(n, 0);
  for (int i = 0; i < n; ++i) {
    const SfmImage& image = graph.images[i];
    if (image.registered || image.keypoints.empty() || pairs_of_image[i].empty() ||
        reconstruction->ExistsImage(image.image_id)) {
      continue;
    }
    if (camera_of_group.count(image.group) == 0) {
      LOG(INFO) << "Resection: " << image.name << " skipped, its camera has no registered image (unknown intrinsics)";
      continue;
    }
    candidate[i] = 1;
    ++s.num_candidates;
  }
  for (int round = 0; round < options.max_num_rounds; ++round) {
    // Most correspondences first, as COLMAP picks its next image.
    std::vector<std::pair<std::vector<Correspondence>, int>> queue;
    for (int i = 0; i < n; ++i) {
      if (!candidate[i]) continue;
      std::vector<Correspondence> c = CollectCorrespondences(graph, pairs_of_image[i], i, *reconstruction);
      if (static_cast<int>(c.size()) >= options.min_num_inliers) queue.emplace_back(std::move(c), i);
    }
    std::stable_sort(queue.begin(), queue.end(),
                     [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
    int registered_this_round = 0;
    for (const auto& [correspondences, i] : queue) {
      SfmImage& image = graph.images[i];
      const camera_t camera_id = camera_of_group.at(image.group);
      const Camera& camera = reconstruction->GetCamera(camera_id);
      const double focal = camera.MeanFocalLength();
      const size_t m = correspondences.size();
      std::vector<Eigen::Vector2d> normalized(m);
      std::vector<Eigen::Vector3d> points(m);
      for (size_t k = 0; k < m; ++k) {
        normalized[k] = camera.CamFromImg(image.keypoints[correspondences[k].keypoint_idx]);
        points[k] = reconstruction->GetPoint3D(correspondences[k].point3D_id).xyz;
      }
      AbsolutePoseRansacOptions ransac;
      ransac.max_error = options.max_error / focal;
      ransac.refinement_loss_scale = options.refinement_loss_scale / focal;
      ransac.max_num_trials = options.max_num_trials;
      ransac.seed = image.image_id;
      const AbsolutePoseRansacResult fit = EstimateAbsolutePose(ransac, normalized, points);
      const double ratio = m > 0 ? static_cast<double>(fit.num_inliers) / m : 0.0;
      if (!fit.success || fit.num_inliers < options.min_num_inliers || ratio < options.min_inlier_ratio) {
        LOG(INFO) << "Resection: " << image.name << " not registered (" << fit.num_inliers << " of " << m
                  << " correspondences are inliers)";
        continue;
      }
      // Observations: inliers within the triangulation's error, each keypoint
      // and each point used once (the closest first).
      std::vector<std::pair<double, size_t>> by_error;
      for (size_t k = 0; k < m; ++k) {
        const double error = focal * NormalizedReprojectionError(fit.pose, normalized[k], points[k]);
        if (fit.inliers[k] && error < options.max_observation_error) by_error.emplace_back(error, k);
      }
      std::sort(by_error.begin(), by_error.end());
      image.rotation = fit.pose.rotation.toRotationMatrix();
      image.center = fit.pose.Center();
      Image out = ModelImage(image, camera_id);
      out.cam_from_world = fit.pose;  // the fit itself, not its round trip through the graph's (R, centre)
      std::map<point3D_t, char> point_used;
      std::vector<std::pair<point2D_t, point3D_t>> observations;
      for (const auto& [error, k] : by_error) {
        const Correspondence& c = correspondences[k];
        if (out.points2D[c.keypoint_idx].HasPoint3D() || point_used[c.point3D_id]) continue;
        out.points2D[c.keypoint_idx].point3D_id = c.point3D_id;
        point_used[c.point3D_id] = 1;
        observations.emplace_back(c.keypoint_idx, c.point3D_id);
      }
      reconstruction->AddImage(std::move(out));
      for (const auto& [keypoint_idx, point3D_id] : observations) {
        Point3D& point = reconstruction->GetPoint3D(point3D_id);
        if (point.error >= 0) {  // keep the mean reprojection error current (BA may be skipped)
          const Eigen::Vector2d xy = image.keypoints[keypoint_idx];
          const std::optional<Eigen::Vector2d> projected =
              camera.ProjectPoint(fit.pose * point.xyz);
          if (projected) {
            const double n = static_cast<double>(point.track.size());
            point.error = (point.error * n + (*projected - xy).norm()) / (n + 1);
          }
        }
        point.track.push_back({image.image_id, keypoint_idx});
      }
      image.registered = true;
      candidate[i] = 0;
      ++s.num_registered;
      ++registered_this_round;
      s.num_observations_added += observations.size();
      LOG(INFO) << "Resection: registered " << image.name << " (" << fit.num_inliers << " of " << m
                << " correspondences are inliers, " << observations.size() << " observations added)";
    }
    if (registered_this_round == 0) break;
  }
}

}  // namespace salientgs
