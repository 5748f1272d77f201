// The mapper's lean in-memory problem: camera groups (shared unknown
// intrinsics), images (keypoints and pose) and verified image pairs. Everything
// after the database read works on these structs, never on SQLite.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/io/types.h"

namespace salientgs {

// Images that share one unknown focal length and one distortion parameter
// (first_order_sfm.md section 2: same DB intrinsics + same folder + same prior flag).
struct CameraGroup {
  camera_t camera_id = 0;  // the smallest DB camera id of the group (written to the model)
  int width = 0;
  int height = 0;
  double cx = 0, cy = 0;          // principal point (DB value, never estimated)
  double db_focal_length = 0;     // DB focal (a grouping key, the focal with a prior)
  bool has_prior_focal_length = false;
  bool estimate_distortion = true;  // false for PINHOLE DB models
  double focal_length = 0;          // current estimate in pixels
  // One-parameter division model in normalised coordinates p = (xy - c) * norm_scale:
  // p_undistorted = p / (1 + alpha |p|^2).
  double alpha = 0;
  double norm_scale = 1;  // 1 / |(cx, cy)|
  // The distortion search's alpha was rejected (at a bound or unsupported).
  bool distortion_rejected = false;
  std::vector<int> image_idxs;

  Eigen::Vector2d Undistort(const Eigen::Vector2d& xy) const;
  // Undistorted pixel -> unit bearing with the current focal length.
  Eigen::Vector3d Bearing(const Eigen::Vector2d& undistorted_xy) const;
};

struct SfmImage {
  image_t image_id = 0;
  std::string name;
  int group = -1;
  bool registered = false;
  std::vector<Eigen::Vector2d> keypoints;    // raw pixels (DB)
  std::vector<Eigen::Vector2d> undistorted;  // pixels after the division model
  // Pose: x_cam = rotation * (X - center).
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
};

enum class PairType { kEpipolar, kHomography };

struct ImagePair {
  int image_idx1 = -1;  // image_idx1 < image_idx2 (= DB id order)
  int image_idx2 = -1;
  PairType type = PairType::kEpipolar;
  // F (x2^T F x1 = 0) or H (x2 ~ H x1) in (undistorted) pixels.
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();
  std::vector<Eigen::Vector2i> matches;  // keypoint index pairs
  // Relative pose x2 ~ rotation * x1 + translation (unit), from decomposition
  // (stage 3) and then from translation estimation with fixed rotations (stage 6).
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  int num_inliers = 0;       // supporters of the decomposed pose
  bool valid_rotation = false;
  bool valid_translation = false;
  // Per match: unit-sphere epipolar error of the decomposed pose (track ordering).
  std::vector<float> match_errors;
  // Per match: still used (consistent with the tracks, not pruned).
  std::vector<char> match_active;
};

struct ViewGraph {
  std::vector<CameraGroup> groups;
  std::vector<SfmImage> images;  // sorted by image_id
  std::vector<ImagePair> pairs;

  int NumRegistered() const;
  // Recomputes every image's undistorted keypoints from its group's alpha.
  void UndistortKeypoints();
};

// The union over images of each image's k best pairs (highest score; scores[q]
// belongs to pairs[q]); k <= 0 keeps all. Bounds the cost of the global stages
// on dense view graphs: each image keeps its strongest connections.
std::vector<int> SelectStrongestPairsPerImage(const ViewGraph& graph, const std::vector<int>& pairs,
                                              const std::vector<size_t>& scores, int k);

// Connected components of the registered images over `pairs` (indices into
// graph.pairs), largest first (ties: lowest image index first), each listing
// image indices in ascending order. Unregistered images belong to none.
std::vector<std::vector<int>> ImageComponents(const ViewGraph& graph, const std::vector<int>& pairs);

// How many images each image is coupled to once the others are eliminated:
// the root mean square column count of the Cholesky factor of a matrix with
// the pattern of the image graph (edges: image index pairs; AMD ordering).
// About n / sqrt(3) on a complete graph of n images, the ordering's band on a
// local one. Tells the global stages whether their normal equations are
// better factored sparse or dense, or solved iteratively.
double CholeskyCoupling(int num_images, const std::vector<std::pair<int, int>>& edges);

// Moves the subgraphs induced by disjoint image sets (ascending indices) out of
// `graph`, which is left moved-from. Subgraph k holds images[components[k]] in
// that order, the pairs with both images in it (re-indexed) and every camera
// group (same indices, image_idxs restricted), so camera ids and intrinsics
// estimated on the whole graph carry over. Pairs across sets are dropped.
std::vector<ViewGraph> SplitViewGraph(ViewGraph&& graph, const std::vector<std::vector<int>>& components);

}  // namespace salientgs
