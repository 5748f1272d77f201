#include "colmap_ext/io/reconstruction.h"

#include <algorithm>

#include "colmap_ext/util/logging.h"

namespace salientgs {

size_t Image::NumPoints3D() const {
  return std::count_if(points2D.begin(), points2D.end(),
                       [](const Point2D& p) { return p.HasPoint3D(); });
}

const Camera& Reconstruction::GetCamera(camera_t id) const {
  const auto it = cameras_.find(id);
  if (it == cameras_.end()) THROW_ERROR("The model has no camera with id " << id);
  return it->second;
}
Camera& Reconstruction::GetCamera(camera_t id) {
  return const_cast<Camera&>(static_cast<const Reconstruction*>(this)->GetCamera(id));
}

const Image& Reconstruction::GetImage(image_t id) const {
  const auto it = images_.find(id);
  if (it == images_.end()) THROW_ERROR("The model has no image with id " << id);
  return it->second;
}
Image& Reconstruction::GetImage(image_t id) {
  return const_cast<Image&>(static_cast<const Reconstruction*>(this)->GetImage(id));
}

const Point3D& Reconstruction::GetPoint3D(point3D_t id) const {
  const auto it = points3D_.find(id);
  if (it == points3D_.end()) THROW_ERROR("The model has no 3D point with id " << id);
  return it->second;
}
Point3D& Reconstruction::GetPoint3D(point3D_t id) {
  return const_cast<Point3D&>(static_cast<const Reconstruction*>(this)->GetPoint3D(id));
}

const Image* Reconstruction::FindImageWithName(const std::string& name) const {
  for (const auto& [id, image] : images_) {
    if (image.name == name) return &image;
  }
  return nullptr;
}

void Reconstruction::AddCamera(Camera camera) {
  const camera_t id = camera.camera_id;
  if (cameras_.count(id)) THROW_ERROR("Camera id " << id << " is used twice");
  cameras_.emplace(id, std::move(camera));
  camera_order_.push_back(id);
}

void Reconstruction::AddImage(Image image) {
  const image_t id = image.image_id;
  if (images_.count(id)) THROW_ERROR("Image id " << id << " is used twice");
  images_.emplace(id, std::move(image));
  image_order_.push_back(id);
}

point3D_t Reconstruction::AddPoint3D(Point3D point, point3D_t point3D_id) {
  if (point3D_id == 0) {
    if (max_point3D_id_ >= kInvalidPoint3DId - 1) THROW_ERROR("No free 3D point id left");
    point3D_id = max_point3D_id_ + 1;
  }
  if (point3D_id == kInvalidPoint3DId) {
    THROW_ERROR("3D point id " << point3D_id << " is reserved for 'no 3D point'");
  }
  if (points3D_.count(point3D_id)) THROW_ERROR("3D point id " << point3D_id << " is used twice");
  // A re-added id might still sit in the order list as a deleted entry.
  if (num_deleted_in_order_ > 0) CompactPoint3DOrder();
  points3D_.emplace(point3D_id, std::move(point));
  point3D_order_.push_back(point3D_id);
  max_point3D_id_ = std::max(max_point3D_id_, point3D_id);
  return point3D_id;
}

void Reconstruction::LinkTrack(point3D_t point3D_id) {
  const Point3D& point = GetPoint3D(point3D_id);
  for (const TrackElement& el : point.track) {
    Image& image = GetImage(el.image_id);
    if (el.point2D_idx >= image.points2D.size()) {
      THROW_ERROR("3D point " << point3D_id << " observes point2D " << el.point2D_idx
                              << " of image " << el.image_id << ", which has only "
                              << image.points2D.size() << " 2D points");
    }
    image.points2D[el.point2D_idx].point3D_id = point3D_id;
  }
}

void Reconstruction::DeletePoint3D(point3D_t point3D_id) {
  const auto it = points3D_.find(point3D_id);
  if (it == points3D_.end()) THROW_ERROR("The model has no 3D point with id " << point3D_id);
  for (const TrackElement& el : it->second.track) {
    const auto image_it = images_.find(el.image_id);
    if (image_it == images_.end() || el.point2D_idx >= image_it->second.points2D.size()) continue;
    Point2D& p = image_it->second.points2D[el.point2D_idx];
    if (p.point3D_id == point3D_id) p.point3D_id = kInvalidPoint3DId;
  }
  points3D_.erase(it);
  ++num_deleted_in_order_;
}

void Reconstruction::DeleteImage(image_t image_id, size_t min_track_length) {
  const auto it = images_.find(image_id);
  if (it == images_.end()) THROW_ERROR("The model has no image with id " << image_id);
  std::vector<point3D_t> emptied;
  for (const Point2D& p : it->second.points2D) {
    if (!p.HasPoint3D()) continue;
    const auto point = points3D_.find(p.point3D_id);
    if (point == points3D_.end()) continue;
    std::vector<TrackElement>& track = point->second.track;
    track.erase(std::remove_if(track.begin(), track.end(),
                               [image_id](const TrackElement& e) { return e.image_id == image_id; }),
                track.end());
    if (track.size() < min_track_length) emptied.push_back(p.point3D_id);
  }
  images_.erase(it);
  image_order_.erase(std::find(image_order_.begin(), image_order_.end(), image_id));
  std::sort(emptied.begin(), emptied.end());
  emptied.erase(std::unique(emptied.begin(), emptied.end()), emptied.end());
  for (const point3D_t id : emptied) DeletePoint3D(id);
}

void Reconstruction::CompactPoint3DOrder() const {
  point3D_order_.erase(std::remove_if(point3D_order_.begin(), point3D_order_.end(),
                                      [this](point3D_t id) { return points3D_.count(id) == 0; }),
                       point3D_order_.end());
  num_deleted_in_order_ = 0;
}

const std::vector<point3D_t>& Reconstruction::Point3DIds() const {
  std::lock_guard<std::mutex> lock(compaction_mutex_.mutex);
  if (num_deleted_in_order_ > 0) CompactPoint3DOrder();
  return point3D_order_;
}

void Reconstruction::Verify() const {
  for (const auto& [id, camera] : cameras_) {
    if (camera.camera_id != id) {
      THROW_ERROR("Camera stored under id " << id << " carries id " << camera.camera_id);
    }
    camera.Verify();
  }
  for (const auto& id_and_image : images_) {
    const image_t id = id_and_image.first;  // (a plain variable: lambdas capture it)
    const Image& image = id_and_image.second;
    if (image.image_id != id) {
      THROW_ERROR("Image stored under id " << id << " carries id " << image.image_id);
    }
    if (!cameras_.count(image.camera_id)) {
      THROW_ERROR("Image " << id << " (" << image.name << ") refers to camera " << image.camera_id
                           << ", which is not in the model");
    }
    for (size_t idx = 0; idx < image.points2D.size(); ++idx) {
      const point3D_t pid = image.points2D[idx].point3D_id;
      if (pid == kInvalidPoint3DId) continue;
      const auto it = points3D_.find(pid);
      if (it == points3D_.end()) {
        THROW_ERROR("Image " << id << " point2D " << idx << " refers to 3D point " << pid
                             << ", which is not in the model");
      }
      const auto& track = it->second.track;
      const bool found = std::any_of(track.begin(), track.end(), [&](const TrackElement& el) {
        return el.image_id == id && el.point2D_idx == idx;
      });
      if (!found) {
        THROW_ERROR("Image " << id << " point2D " << idx << " refers to 3D point " << pid
                             << ", whose track does not contain it");
      }
    }
  }
  for (const auto& [pid, point] : points3D_) {
    for (const TrackElement& el : point.track) {
      const auto it = images_.find(el.image_id);
      if (it == images_.end()) {
        THROW_ERROR("3D point " << pid << " is observed by image " << el.image_id
                                << ", which is not in the model");
      }
      if (el.point2D_idx >= it->second.points2D.size()) {
        THROW_ERROR("3D point " << pid << " observes point2D " << el.point2D_idx << " of image "
                                << el.image_id << ", which has only "
                                << it->second.points2D.size() << " 2D points");
      }
      if (it->second.points2D[el.point2D_idx].point3D_id != pid) {
        THROW_ERROR("3D point " << pid << " observes point2D " << el.point2D_idx << " of image "
                                << el.image_id << ", but that 2D point does not refer back to it");
      }
    }
  }
}

double Reconstruction::ComputeMeanReprojectionError() const {
  double sum = 0;
  size_t count = 0;
  for (const auto& [pid, point] : points3D_) {
    for (const TrackElement& el : point.track) {
      const Image& image = GetImage(el.image_id);
      const Camera& camera = GetCamera(image.camera_id);
      if (el.point2D_idx >= image.points2D.size()) continue;
      const auto proj = camera.ProjectPoint(image.cam_from_world * point.xyz);
      if (!proj) continue;  // behind the camera: not a finite error
      sum += (*proj - image.points2D[el.point2D_idx].xy).norm();
      ++count;
    }
  }
  return count == 0 ? 0.0 : sum / count;
}

size_t Reconstruction::ComputeNumObservations() const {
  size_t n = 0;
  for (const auto& [pid, point] : points3D_) n += point.track.size();
  return n;
}

}  // namespace salientgs
