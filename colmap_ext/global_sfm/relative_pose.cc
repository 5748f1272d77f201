#include "colmap_ext/global_sfm/relative_pose.h"

#include <algorithm>

#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool RelativePoseOptions::Check() const {
  CHECK_OPTION_GT(max_epipolar_error, 0.0);
  CHECK_OPTION_GE(min_num_inliers, 5);
  CHECK_OPTION_GE(max_num_selection_matches, 10);
  return true;
}

std::vector<std::vector<Eigen::Vector3d>> ComputeBearings(const ViewGraph& graph) {
  std::vector<std::vector<Eigen::Vector3d>> bearings(graph.images.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < static_cast<int>(graph.images.size()); ++i) {
    const SfmImage& image = graph.images[i];
    const CameraGroup& group = graph.groups[image.group];
    bearings[i].resize(image.undistorted.size());
    for (size_t k = 0; k < image.undistorted.size(); ++k) bearings[i][k] = group.Bearing(image.undistorted[k]);
  }
  return bearings;
}

namespace {

// Error of a match under a candidate; negative when the match does not support it.
double SupportError(const RelativePoseCandidate& c, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2) {
  const Eigen::Vector3d r1 = c.rotation * x1;
  if (c.translation.squaredNorm() == 0) {
    // Pure rotation: angular distance of the rotated ray.
    return r1.cross(x2).norm();
  }
  const double e = std::abs(x2.dot(c.translation.cross(r1)));
  return RaysCheiral(r1, x2, c.translation) ? e : -1.0 - e;
}

// The candidate with most supporters, chosen on an evenly strided subset (the candidates differ
// grossly); -1 when there is none.
int SelectCandidate(const RelativePoseOptions& options, const std::vector<RelativePoseCandidate>& candidates,
                    const ImagePair& pair, const std::vector<Eigen::Vector3d>& bearings1,
                    const std::vector<Eigen::Vector3d>& bearings2) {
  int best = -1, best_support = -1;
  const size_t stride = (pair.matches.size() + options.max_num_selection_matches - 1) / options.max_num_selection_matches;
  for (size_t c = 0; c < candidates.size(); ++c) {
    int support = 0;
    for (size_t k = 0; k < pair.matches.size(); k += stride) {
      const Eigen::Vector2i& m = pair.matches[k];
      const double e = SupportError(candidates[c], bearings1[m(0)], bearings2[m(1)]);
      support += (e >= 0 && e < options.max_epipolar_error) ? 1 : 0;
    }
    if (support > best_support) {
      best = static_cast<int>(c);
      best_support = support;
    }
  }
  return best;
}

// Supporters of a candidate on all matches; fills errors (one per match) when given.
int CountSupport(const RelativePoseOptions& options, const RelativePoseCandidate& candidate, const ImagePair& pair,
                 const std::vector<Eigen::Vector3d>& bearings1, const std::vector<Eigen::Vector3d>& bearings2,
                 std::vector<float>* errors) {
  int support = 0;
  for (size_t k = 0; k < pair.matches.size(); ++k) {
    // The keypoints are addressed at random: fetch ahead to overlap the cache misses.
    if (k + 16 < pair.matches.size()) {
      __builtin_prefetch(bearings1[pair.matches[k + 16](0)].data());
      __builtin_prefetch(bearings2[pair.matches[k + 16](1)].data());
    }
    const double e = SupportError(candidate, bearings1[pair.matches[k](0)], bearings2[pair.matches[k](1)]);
    if (errors) (*errors)[k] = static_cast<float>(std::abs(e));
    support += (e >= 0 && e < options.max_epipolar_error) ? 1 : 0;
  }
  return support;
}

}  // namespace

void EstimateRelativePoses(const RelativePoseOptions& options,
                           const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper relative pose options");
  int num_from_homography = 0;
#pragma omp parallel for schedule(dynamic, 4) reduction(+ : num_from_homography)
  for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
    ImagePair& pair = graph->pairs[p];
    const int i1 = pair.image_idx1, i2 = pair.image_idx2;
    const CameraGroup& g1 = graph->groups[graph->images[i1].group];
    const CameraGroup& g2 = graph->groups[graph->images[i2].group];
    Eigen::Matrix3d K1, K2;
    K1 << g1.focal_length, 0, g1.cx, 0, g1.focal_length, g1.cy, 0, 0, 1;
    K2 << g2.focal_length, 0, g2.cx, 0, g2.focal_length, g2.cy, 0, 0, 1;
    std::vector<RelativePoseCandidate> candidates;
    if (pair.type == PairType::kEpipolar) {
      const auto four = DecomposeEssentialMatrix(K2.transpose() * pair.matrix * K1);
      candidates.assign(four.begin(), four.end());
    } else {
      candidates = DecomposeHomographyMatrix(K2.inverse() * pair.matrix * K1);
    }
    const int best = SelectCandidate(options, candidates, pair, bearings[i1], bearings[i2]);
    pair.match_errors.assign(pair.matches.size(), 1.0f);
    pair.match_active.assign(pair.matches.size(), 1);
    RelativePoseCandidate chosen;
    pair.num_inliers = 0;
    if (best >= 0) {
      chosen = candidates[best];
      pair.num_inliers = CountSupport(options, chosen, pair, bearings[i1], bearings[i2], &pair.match_errors);
    }
    // A fundamental matrix of a (nearly) planar scene is poorly determined: which of F and H
    // two-view verification reports for such a pair is down to its RANSAC's random draws. When
    // the essential matrix leaves too few supporters, the homography of the same matches
    // decides instead, so the pair's fate does not depend on that draw.
    if (pair.type == PairType::kEpipolar && pair.num_inliers < options.min_num_inliers &&
        pair.matches.size() >= static_cast<size_t>(options.min_num_inliers)) {
      const SfmImage& image1 = graph->images[i1];
      const SfmImage& image2 = graph->images[i2];
      std::vector<Eigen::Vector2d> points1(pair.matches.size()), points2(pair.matches.size());
      for (size_t k = 0; k < pair.matches.size(); ++k) {
        points1[k] = image1.undistorted[pair.matches[k](0)];
        points2[k] = image2.undistorted[pair.matches[k](1)];
      }
      const Eigen::Matrix3d H = FitHomographyIrls(points1, points2, Eigen::Matrix3d::Zero(), 3);
      const std::vector<RelativePoseCandidate> planar = DecomposeHomographyMatrix(K2.inverse() * H * K1);
      const int h = SelectCandidate(options, planar, pair, bearings[i1], bearings[i2]);
      if (h >= 0) {
        std::vector<float> errors(pair.matches.size());
        const int support = CountSupport(options, planar[h], pair, bearings[i1], bearings[i2], &errors);
        if (support > pair.num_inliers) {
          chosen = planar[h];
          pair.num_inliers = support;
          pair.match_errors = std::move(errors);
          num_from_homography += support >= options.min_num_inliers ? 1 : 0;
        }
      }
    }
    if (pair.num_inliers == 0 && best < 0) {
      pair.valid_rotation = false;
      continue;
    }
    pair.rotation = chosen.rotation;
    pair.translation = chosen.translation;
    pair.valid_rotation = pair.num_inliers >= options.min_num_inliers;
  }
  if (num_from_homography > 0) {
    LOG(INFO) << num_from_homography << " epipolar pairs take their relative pose from a homography of their matches "
              << "(the essential matrix left fewer than " << options.min_num_inliers << " supporters)";
  }
}

}  // namespace salientgs
