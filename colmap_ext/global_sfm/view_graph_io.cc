#include "colmap_ext/global_sfm/view_graph_io.h"

#include <algorithm>
#include <map>
#include <tuple>
#include <unordered_map>

#include "colmap_ext/io/database.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool ViewGraphReadOptions::Check() const {
  CHECK_OPTION_GE(min_num_inliers, 5);
  return true;
}

namespace {

std::string Folder(const std::string& name) {
  const size_t slash = name.rfind('/');
  return slash == std::string::npos ? std::string() : name.substr(0, slash);
}

// Images with equal keys share intrinsics (same DB parameters, size, folder, prior flag).
using GroupKey = std::tuple<int, uint64_t, uint64_t, std::vector<double>, std::string, bool>;

}  // namespace

ViewGraph ReadViewGraph(const std::string& database_path, const ViewGraphReadOptions& options,
                        ViewGraphReadSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid view graph read options");
  ViewGraphReadSummary local_summary;
  ViewGraphReadSummary& s = summary ? *summary : local_summary;
  s = ViewGraphReadSummary();
  const Database database(database_path, /*create=*/false, DatabaseAccess::kReadOnly);

  std::map<camera_t, Camera> cameras;
  for (Camera& camera : database.ReadAllCameras()) cameras.emplace(camera.camera_id, std::move(camera));
  std::vector<Image> db_images = database.ReadAllImages();
  std::sort(db_images.begin(), db_images.end(),
            [](const Image& a, const Image& b) { return a.image_id < b.image_id; });
  THROW_CHECK_MSG(!db_images.empty(), "the database " << database_path << " has no images");

  ViewGraph graph;
  std::map<GroupKey, int> group_of_key;
  std::unordered_map<image_t, int> idx_of_image_id;
  graph.images.resize(db_images.size());
  s.num_images = static_cast<int>(db_images.size());
  for (size_t i = 0; i < db_images.size(); ++i) {
    const Image& db_image = db_images[i];
    const auto cam_it = cameras.find(db_image.camera_id);
    THROW_CHECK_MSG(cam_it != cameras.end(), "image " << db_image.name << " refers to camera "
                                                      << db_image.camera_id << ", which is not in "
                                                      << database_path);
    const Camera& camera = cam_it->second;
    camera.Verify();
    const GroupKey key{static_cast<int>(camera.model_id), camera.width, camera.height, camera.params,
                       options.group_by_folder ? Folder(db_image.name) : std::string(),
                       camera.has_prior_focal_length};
    auto [it, inserted] = group_of_key.emplace(key, static_cast<int>(graph.groups.size()));
    if (inserted) {
      CameraGroup group;
      group.camera_id = camera.camera_id;
      group.width = static_cast<int>(camera.width);
      group.height = static_cast<int>(camera.height);
      group.cx = camera.PrincipalPointX();
      group.cy = camera.PrincipalPointY();
      group.db_focal_length = camera.MeanFocalLength();
      group.focal_length = group.db_focal_length;
      group.has_prior_focal_length = camera.has_prior_focal_length;
      group.estimate_distortion = !camera.IsPinhole();
      const double radius = std::hypot(group.cx, group.cy);
      group.norm_scale = radius > 0 ? 1.0 / radius : 1.0;
      graph.groups.push_back(group);
    }
    CameraGroup& group = graph.groups[it->second];
    group.camera_id = std::min(group.camera_id, camera.camera_id);
    group.image_idxs.push_back(static_cast<int>(i));

    SfmImage& image = graph.images[i];
    image.image_id = db_image.image_id;
    image.name = db_image.name;
    image.group = it->second;
    if (database.ExistsKeypoints(db_image.image_id)) {
      const FeatureKeypoints keypoints = database.ReadKeypoints(db_image.image_id);
      image.keypoints.reserve(keypoints.size());
      for (const FeatureKeypoint& kp : keypoints) image.keypoints.emplace_back(kp.x, kp.y);
    }
    image.registered = !image.keypoints.empty();
    if (!image.registered) ++s.num_images_without_keypoints;
    idx_of_image_id[db_image.image_id] = static_cast<int>(i);
  }

  for (auto& [pair_id, geometry] : database.ReadTwoViewGeometries()) {
    ++s.num_pairs_read;
    const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
    const auto it1 = idx_of_image_id.find(id1);
    const auto it2 = idx_of_image_id.find(id2);
    if (it1 == idx_of_image_id.end() || it2 == idx_of_image_id.end()) {
      ++s.num_pairs_skipped_camera;
      continue;
    }
    const int config = static_cast<int>(geometry.config);
    ImagePair pair;
    pair.image_idx1 = it1->second;
    pair.image_idx2 = it2->second;
    if (config == 2 || config == 3 || config == 8) {
      pair.type = PairType::kEpipolar;
      pair.matrix = geometry.F;
      if (!(pair.matrix.norm() > 0) && config == 2) {
        // E -> F with the DB intrinsics: F = K2^-T E K1^-1 (only an IRLS start).
        const Eigen::Matrix3d K1 = cameras.at(db_images[pair.image_idx1].camera_id).CalibrationMatrix();
        const Eigen::Matrix3d K2 = cameras.at(db_images[pair.image_idx2].camera_id).CalibrationMatrix();
        pair.matrix = K2.inverse().transpose() * geometry.E * K1.inverse();
      }
    } else if (config == 4 || config == 5 || config == 6) {
      if (!options.use_homography_pairs) {
        ++s.num_pairs_skipped_config;
        continue;
      }
      pair.type = PairType::kHomography;
      pair.matrix = geometry.H;
    } else {
      ++s.num_pairs_skipped_config;  // undefined, degenerate, watermark
      continue;
    }
    if (static_cast<int>(geometry.inlier_matches.size()) < options.min_num_inliers) {
      ++s.num_pairs_skipped_inliers;
      continue;
    }
    const SfmImage& image1 = graph.images[pair.image_idx1];
    const SfmImage& image2 = graph.images[pair.image_idx2];
    if (!image1.registered || !image2.registered) {
      ++s.num_pairs_skipped_camera;
      continue;
    }
    pair.matches.reserve(geometry.inlier_matches.size());
    for (const FeatureMatch& m : geometry.inlier_matches) {
      THROW_CHECK_MSG(m.point2D_idx1 < image1.keypoints.size() && m.point2D_idx2 < image2.keypoints.size(),
                      "a verified match of images " << image1.name << " and " << image2.name << " in "
                                                    << database_path << " refers to a missing keypoint");
      pair.matches.emplace_back(m.point2D_idx1, m.point2D_idx2);
    }
    s.num_matches += pair.matches.size();
    (pair.type == PairType::kEpipolar ? s.num_pairs_epipolar : s.num_pairs_homography)++;
    graph.pairs.push_back(std::move(pair));
  }
  std::sort(graph.pairs.begin(), graph.pairs.end(), [](const ImagePair& a, const ImagePair& b) {
    return std::tie(a.image_idx1, a.image_idx2) < std::tie(b.image_idx1, b.image_idx2);
  });
  graph.UndistortKeypoints();
  return graph;
}

}  // namespace salientgs
