#include "colmap_ext/global_sfm/pose_evaluation.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>

#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/util/json.h"

namespace salientgs {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

}  // namespace

double PoseAuc(std::vector<double> errors, double threshold) {
  if (errors.empty()) return 0;
  std::sort(errors.begin(), errors.end());
  const double n = static_cast<double>(errors.size());
  double area = 0, prev_e = 0, prev_r = 0;
  for (size_t k = 0; k < errors.size(); ++k) {
    const double e = std::min(errors[k], threshold);
    area += (e - prev_e) * prev_r;  // the recall is a step function
    if (errors[k] >= threshold) {
      prev_e = threshold;
      break;
    }
    prev_e = e;
    prev_r = (k + 1) / n;
  }
  area += (threshold - prev_e) * prev_r;
  return area / threshold;
}

bool EstimateSim3(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst, double* scale,
                  Eigen::Matrix3d* R, Eigen::Vector3d* t) {
  if (src.size() < 3 || src.size() != dst.size()) return false;
  Eigen::Matrix3Xd a(3, src.size()), b(3, dst.size());
  for (size_t k = 0; k < src.size(); ++k) {
    a.col(k) = src[k];
    b.col(k) = dst[k];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(a, b, true);
  if (!T.allFinite()) return false;
  *scale = T.block<3, 3>(0, 0).col(0).norm();
  *R = T.block<3, 3>(0, 0) / *scale;
  *t = T.block<3, 1>(0, 3);
  return true;
}

PoseEvaluation EvaluatePoses(const Reconstruction& model, const Reconstruction& ground_truth) {
  PoseEvaluation ev;
  std::vector<const Image*> gt_images, est_images;
  for (image_t id : ground_truth.ImageIds()) {
    const Image& gt = ground_truth.GetImage(id);
    gt_images.push_back(&gt);
    est_images.push_back(model.FindImageWithName(gt.name));
  }
  ev.num_gt_images = static_cast<int>(gt_images.size());
  std::vector<Eigen::Vector3d> src, dst;
  for (size_t k = 0; k < gt_images.size(); ++k) {
    if (!est_images[k]) continue;
    ++ev.num_registered;
    src.push_back(est_images[k]->ProjectionCenter());
    dst.push_back(gt_images[k]->ProjectionCenter());
  }
  double scale = 1;
  Eigen::Matrix3d R_align = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_align = Eigen::Vector3d::Zero();
  if (EstimateSim3(src, dst, &scale, &R_align, &t_align)) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& c : dst) centroid += c;
    centroid /= dst.size();
    std::vector<double> spread, center_errors, rotation_errors;
    for (const auto& c : dst) spread.push_back((c - centroid).norm());
    const double scene_scale = std::max(1e-12, Median(spread));
    size_t q = 0;
    for (size_t k = 0; k < gt_images.size(); ++k) {
      if (!est_images[k]) continue;
      center_errors.push_back((scale * R_align * src[q] + t_align - dst[q]).norm());
      ++q;
      const Eigen::Matrix3d R_est = est_images[k]->cam_from_world.rotation.toRotationMatrix() * R_align.transpose();
      const Eigen::Matrix3d R_gt = gt_images[k]->cam_from_world.rotation.toRotationMatrix();
      rotation_errors.push_back(RotationAngle(R_gt * R_est.transpose()) * kRadToDeg);
    }
    ev.median_center_error = Median(center_errors);
    ev.median_relative_center_error = ev.median_center_error / scene_scale;
    ev.median_rotation_error = Median(rotation_errors);
    ev.max_rotation_error = *std::max_element(rotation_errors.begin(), rotation_errors.end());
  } else {
    ev.median_rotation_error = ev.max_rotation_error = std::numeric_limits<double>::infinity();
    ev.median_center_error = ev.median_relative_center_error = std::numeric_limits<double>::infinity();
  }
  std::vector<double> pair_errors, rot_errors, trans_errors;
  for (size_t a = 0; a < gt_images.size(); ++a) {
    for (size_t b = a + 1; b < gt_images.size(); ++b) {
      if (!est_images[a] || !est_images[b]) {
        pair_errors.push_back(std::numeric_limits<double>::infinity());
        continue;
      }
      const Rigid3d gt_rel = gt_images[b]->cam_from_world * gt_images[a]->cam_from_world.Inverse();
      const Rigid3d est_rel = est_images[b]->cam_from_world * est_images[a]->cam_from_world.Inverse();
      const double rot = RotationAngle((gt_rel.rotation.conjugate() * est_rel.rotation).toRotationMatrix()) * kRadToDeg;
      const double trans = AngleBetween(gt_rel.translation, est_rel.translation);
      rot_errors.push_back(rot);
      trans_errors.push_back(trans);
      pair_errors.push_back(std::max(rot, trans));
    }
  }
  ev.median_relative_rotation_error = Median(rot_errors);
  ev.median_relative_translation_error = Median(trans_errors);
  ev.auc1 = 100 * PoseAuc(pair_errors, 1.0);
  ev.auc3 = 100 * PoseAuc(pair_errors, 3.0);
  ev.auc5 = 100 * PoseAuc(pair_errors, 5.0);
  for (camera_t id : model.CameraIds()) {
    ev.focal_lengths.emplace_back(std::to_string(id), model.GetCamera(id).MeanFocalLength());
  }
  return ev;
}

std::string PoseEvaluation::ToJson() const {
  Json focal = Json::object();
  for (const auto& [id, f] : focal_lengths) focal[id] = JsonNumber(f);
  const Json js = {{"num_gt_images", num_gt_images},
                   {"num_registered", num_registered},
                   {"median_rotation_error_deg", JsonNumber(median_rotation_error)},
                   {"max_rotation_error_deg", JsonNumber(max_rotation_error)},
                   {"median_center_error", JsonNumber(median_center_error)},
                   {"median_relative_center_error", JsonNumber(median_relative_center_error)},
                   {"median_relative_rotation_error_deg", JsonNumber(median_relative_rotation_error)},
                   {"median_relative_translation_error_deg", JsonNumber(median_relative_translation_error)},
                   {"auc1", JsonNumber(auc1)},
                   {"auc3", JsonNumber(auc3)},
                   {"auc5", JsonNumber(auc5)},
                   {"focal_lengths", focal}};
  return js.dump();
}

}  // namespace salientgs
