// Accuracy of a reconstruction against ground truth, images matched by name:
// Sim3 (Umeyama) alignment of the camera centres, absolute rotation errors
// after that alignment, and relative-pose errors / AUC over every image pair of
// the ground truth (as FastMap's eval.py and the SuperGlue AUC: a missing image
// makes all its pairs fail).
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/io/reconstruction.h"

namespace salientgs {

struct PoseEvaluation {
  int num_gt_images = 0;
  int num_registered = 0;  // ground-truth images present in the model
  double median_rotation_error = 0;  // degrees, after alignment
  double max_rotation_error = 0;
  // Centre errors after Sim3 alignment, in ground-truth units and relative to
  // the median distance of the ground-truth centres from their centroid.
  double median_center_error = 0;
  double median_relative_center_error = 0;
  double median_relative_rotation_error = 0;     // degrees, over pairs
  double median_relative_translation_error = 0;  // degrees (direction)
  double auc1 = 0, auc3 = 0, auc5 = 0;           // percent, max(rot, trans) error
  std::vector<std::pair<std::string, double>> focal_lengths;  // model cameras' mean focal, by image name of first use

  std::string ToJson() const;
};

PoseEvaluation EvaluatePoses(const Reconstruction& model, const Reconstruction& ground_truth);

// Area under the recall curve up to `threshold` (same unit as errors), in [0, 1].
double PoseAuc(std::vector<double> errors, double threshold);

// Similarity dst ~ scale * R * src + t (least squares, Umeyama). Needs >= 3 points.
bool EstimateSim3(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                  double* scale, Eigen::Matrix3d* R, Eigen::Vector3d* t);

}  // namespace salientgs
