// Image metrics of held-out views: PSNR (20 log10(1/sqrt(MSE)) on [0,1]) and
// SSIM (11x11 Gaussian window, "valid" windows, the training-loss SSIM), both
// on renders clamped to [0,1], as gsplat's evaluation.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "colmap_ext/io/types.h"
#include "gs_trainer/strategy/importance_sampler.h"

namespace salientgs {

// The file of a view in renders/: "dir/a.jpg" -> "dir_a.png".
std::string RenderFileName(const std::string& image_name);

double ComputePsnr(const std::vector<float>& render, const std::vector<float>& target);
double ComputeSsim(const std::vector<float>& render, const std::vector<float>& target, int width, int height);

struct ViewMetrics {
  std::string name;
  double psnr = 0;  // at the input (SfM) pose
  double ssim = 0;
  // After the held-out pose fit on frozen Gaussians (--GsTrain.test_pose_steps; NaN: not run).
  double psnr_pose_fit = std::numeric_limits<double>::quiet_NaN();
  double ssim_pose_fit = std::numeric_limits<double>::quiet_NaN();
  double pose_fit_rotation_deg = 0;   // how far the fit turned the pose
  double pose_fit_center_change = 0;  // and moved its centre (world units)
};

// What joint pose refinement did to the training poses.
struct PoseRefinementSummary {
  bool enabled = false;
  int num_views = 0;
  double median_rotation_change_deg = 0, max_rotation_change_deg = 0;
  double median_center_change = 0, max_center_change = 0;  // world units
  double final_reprojection_error = 0;  // px, mean over the training views' observations (0: no BA)
  double median_track_point_change = 0, max_track_point_change = 0;  // world units (0: fixed points)
};

// What intrinsics refinement did to one COLMAP camera (pixels of the input model).
struct IntrinsicsChange {
  camera_t camera_id = 0;
  double fx_before = 0, fx_after = 0, fy_before = 0, fy_after = 0;
  double cx_before = 0, cx_after = 0, cy_before = 0, cy_after = 0;
};

struct TrainingReport {
  std::string device;
  std::string split;  // "test" (held-out views) or "train" (no --GsTrain.eval)
  int iterations = 0;
  int64_t num_gaussians = 0;
  double train_seconds = 0;
  double iterations_per_second = 0;
  int64_t peak_gpu_memory_bytes = 0;  // 0 on the CPU
  std::vector<ViewMetrics> views;
  PoseRefinementSummary poses;
  std::vector<IntrinsicsChange> intrinsics;  // empty without --GsTrain.intrinsics_opt
  double MeanPsnr() const;
  double MeanSsim() const;
  // Means after the held-out pose fit (NaN when it did not run).
  double MeanPsnrPoseFit() const;
  double MeanSsimPoseFit() const;
};

// One row of the training log, recorded every --GsTrain.log_every iterations.
struct TrainingLogRow {
  int iteration = 0;
  double loss = 0, l1 = 0, ssim = 0;
  int64_t num_gaussians = 0;
  double seconds = 0;  // training time so far
  double reprojection_error = 0;  // mean BA residual of the step (px; 0: no BA term)
  ImportanceDiagnostics importance;  // the latest importance pass (iteration -1: none yet)
};

// Held-out PSNR during training, every --GsTrain.eval_every iterations.
struct HeldOutEvalRow {
  int iteration = 0;
  int64_t num_gaussians = 0;
  double seconds = 0;    // training time so far (evaluations not counted)
  double mean_psnr = 0;  // over the held-out views at their current poses
};

// metrics.json, written atomically.
void WriteMetricsJson(const std::string& path, const TrainingReport& report);
// Its reader (the report's): what WriteMetricsJson wrote (absent or null fields stay at their
// defaults; NaN for the pose-fit metrics). Throws salientgs::Error naming the file when it is not
// JSON or not an object; never anything else.
TrainingReport ReadMetricsJson(const std::string& path);
TrainingReport ParseMetricsJson(const std::string& text, const std::string& source);
// training_log.csv, written atomically: iteration, loss, l1, ssim, num_gaussians, seconds,
// reprojection_error, then the latest importance pass's diagnostics (imp_iteration, imp_mean,
// imp_p50, imp_p90, imp_p99, imp_max, imp_above_tau, red_above_tau, ess_birth, ess_relocation,
// ess_opacity, tv_birth; empty before the first pass).
void WriteTrainingLogCsv(const std::string& path, const std::vector<TrainingLogRow>& rows);
// eval_log.csv, written atomically: iteration, num_gaussians, seconds, mean_psnr.
void WriteEvalLogCsv(const std::string& path, const std::vector<HeldOutEvalRow>& rows);

}  // namespace salientgs
