// An in-memory COLMAP sparse model: cameras, registered images with their 2D
// points, and 3D points with tracks.
#pragma once

#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/io/camera.h"
#include "colmap_ext/io/rigid3.h"
#include "colmap_ext/io/types.h"

namespace salientgs {

struct Point2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // pixels, 0.5-centred convention
  point3D_t point3D_id = kInvalidPoint3DId;
  bool HasPoint3D() const { return point3D_id != kInvalidPoint3DId; }
};

struct Image {
  image_t image_id = 0;
  std::string name;  // relative to the image folder, '/' separators
  camera_t camera_id = 0;
  Rigid3d cam_from_world;
  std::vector<Point2D> points2D;  // all keypoints, in keypoint order
  // Database-only pose priors (COLMAP 3.8 images.prior_*); NaN = NULL.
  Eigen::Vector4d prior_qvec = Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d prior_tvec = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());

  Eigen::Vector3d ProjectionCenter() const { return cam_from_world.Center(); }
  size_t NumPoints3D() const;
};

struct TrackElement {
  image_t image_id = 0;
  point2D_t point2D_idx = 0;
};

struct Point3D {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Matrix<uint8_t, 3, 1> color = Eigen::Matrix<uint8_t, 3, 1>::Zero();
  double error = -1.0;  // mean reprojection error in pixels, -1 = unknown
  std::vector<TrackElement> track;
};

// Records keep their insertion order (for a model read from disk: the file
// order), and writers use that order, so re-writing COLMAP's files is
// byte-identical. Lookups by id are O(log n).
class Reconstruction {
 public:
  size_t NumCameras() const { return cameras_.size(); }
  size_t NumImages() const { return images_.size(); }
  size_t NumPoints3D() const { return points3D_.size(); }

  bool ExistsCamera(camera_t id) const { return cameras_.count(id) > 0; }
  bool ExistsImage(image_t id) const { return images_.count(id) > 0; }
  bool ExistsPoint3D(point3D_t id) const { return points3D_.count(id) > 0; }

  // Throw salientgs::Error for a missing id.
  const Camera& GetCamera(camera_t id) const;
  Camera& GetCamera(camera_t id);
  const Image& GetImage(image_t id) const;
  Image& GetImage(image_t id);
  const Point3D& GetPoint3D(point3D_t id) const;
  Point3D& GetPoint3D(point3D_t id);
  // The image with this name, or nullptr.
  const Image* FindImageWithName(const std::string& name) const;

  // Add* throw when the id already exists.
  void AddCamera(Camera camera);
  void AddImage(Image image);
  // Adds a point with the given id (0 = next free id) and returns its id.
  // Does not touch the images' points2D: see LinkTrack.
  point3D_t AddPoint3D(Point3D point, point3D_t point3D_id = 0);
  // Sets images[e.image_id].points2D[e.point2D_idx].point3D_id for every track element.
  void LinkTrack(point3D_t point3D_id);
  // Removes the point and clears its observations in the images.
  void DeletePoint3D(point3D_t point3D_id);
  // Removes the image and its observations; points left with fewer than
  // min_track_length observations are deleted. The camera stays.
  void DeleteImage(image_t image_id, size_t min_track_length = 2);

  // Ids in insertion order.
  const std::vector<camera_t>& CameraIds() const { return camera_order_; }
  const std::vector<image_t>& ImageIds() const { return image_order_; }
  // (Deleted points are dropped from this list lazily; thread-safe.)
  const std::vector<point3D_t>& Point3DIds() const;

  const std::map<camera_t, Camera>& Cameras() const { return cameras_; }
  const std::map<image_t, Image>& Images() const { return images_; }
  const std::map<point3D_t, Point3D>& Points3D() const { return points3D_; }

  // Throws salientgs::Error naming the first inconsistency: an image whose
  // camera is missing, a track element outside its image's points2D, a
  // points2D entry that does not refer back to the point, a bad camera.
  void Verify() const;

  // Mean reprojection error over all observations (pixels), under our camera model.
  double ComputeMeanReprojectionError() const;
  size_t ComputeNumObservations() const;

 private:
  std::map<camera_t, Camera> cameras_;
  std::map<image_t, Image> images_;
  std::map<point3D_t, Point3D> points3D_;
  std::vector<camera_t> camera_order_;
  std::vector<image_t> image_order_;
  // Point ids in insertion order; may still hold deleted ids until the next
  // Point3DIds() call compacts it (DeletePoint3D stays O(log n)).
  mutable std::vector<point3D_t> point3D_order_;
  mutable size_t num_deleted_in_order_ = 0;
  // Guards the lazy compaction; copies get a fresh mutex.
  struct CompactionMutex {
    std::mutex mutex;
    CompactionMutex() = default;
    CompactionMutex(const CompactionMutex&) {}
    CompactionMutex& operator=(const CompactionMutex&) { return *this; }
  };
  mutable CompactionMutex compaction_mutex_;
  void CompactPoint3DOrder() const;
  point3D_t max_point3D_id_ = 0;
};

}  // namespace salientgs
