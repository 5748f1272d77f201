// The training loop of gs_train (gsplat order, gaussian_splatting.md §14.1):
// pick an image, set the SH degree, TrainStep (render + loss + backward, with
// the BA term when poses are refined), the pose (and intrinsics) step, the
// track points' step, Adam, MCMC refine when due, SGLD noise; after every
// epoch, one pose step per held-out view on the frozen Gaussians (when fitted
// during training). Checkpoints, the NaN/Inf guard and the progress line live
// here; the math lives in the backend.
#pragma once

#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "gs_trainer/io/checkpoint.h"
#include "gs_trainer/pose/intrinsics_refiner.h"
#include "gs_trainer/pose/pose_refiner.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/scene/training_scene.h"
#include "gs_trainer/strategy/mcmc_strategy.h"
#include "gs_trainer/train/gs_train_options.h"
#include "gs_trainer/train/metrics.h"

namespace salientgs {

class GsTrainer {
 public:
  // `scene` must outlive the trainer. `sampler` null = the importance-guided
  // sampler when --GsTrain.importance_guidance is on, else the opacity sampler.
  GsTrainer(const GsTrainOptions& options, const TrainingScene* scene, std::unique_ptr<Backend> backend,
            std::unique_ptr<GaussianSampler> sampler = nullptr);

  // Fresh start: Gaussians from the scene's points (or random), images uploaded.
  void Initialize();
  // Continue from a checkpoint (instead of Initialize).
  void Restore(const TrainingCheckpoint& checkpoint);
  // The run's state now (between TrainUntil calls: its timings are complete).
  TrainingCheckpoint MakeCheckpoint() const;

  // Runs iterations up to (excluding) `until` (<= options.iterations). When
  // `checkpoint_path` is set, writes a checkpoint every checkpoint_every
  // iterations. Throws salientgs::Error when the loss or the parameters
  // become non-finite, naming the last good checkpoint.
  void TrainUntil(int until, const std::string& checkpoint_path = "");

  // Renders `views` with the full SH degree and scores them; when
  // `render_dir` is set, writes <stem>.png = render beside ground truth.
  // scene->train is rendered with the live (refined) training cameras,
  // scene->test at the SfM poses with the refined intrinsics of their cameras.
  std::vector<ViewMetrics> Evaluate(const std::vector<TrainingView>& views, const std::string& render_dir);
  // The held-out views (scene->test): metrics at their SfM poses and, when
  // test_pose_steps > 0, again after fitting each pose to its photo with the
  // Gaussians frozen (photometric loss only; ViewMetrics::*_pose_fit). Renders
  // (at the fitted poses when fitted) go to render_dir when set.
  std::vector<ViewMetrics> EvaluateHeldOut(const std::string& render_dir);

  // Live training cameras, index-aligned with scene->train.
  const std::vector<RenderCamera>& training_cameras() const { return cameras_; }
  // Current pose of a training view (refined when --GsTrain.pose_opt is on).
  Rigid3d TrainingPose(int view) const;
  // Poses of the held-out views: fitted during training or by EvaluateHeldOut (their SfM poses before,
  // or without a fit).
  Rigid3d HeldOutPose(int view) const;
  // The BA term's track points now (index-aligned with scene->points; refined when free).
  std::vector<Eigen::Vector3d> TrackPoints() const;
  // Null when --GsTrain.pose_opt is off.
  const PoseRefiner* pose_refiner() const { return poses_.get(); }
  // Null when --GsTrain.intrinsics_opt is off.
  const IntrinsicsRefiner* intrinsics_refiner() const { return intrinsics_.get(); }
  // The current intrinsics of COLMAP camera `camera_id` (training resolution;
  // refined when --GsTrain.intrinsics_opt is on and a training view uses it),
  // `fallback` otherwise.
  PinholeIntrinsics CameraIntrinsics(camera_t camera_id, const PinholeIntrinsics& fallback) const;
  // Held-out view k's render camera: its current pose (fitted by EvaluateHeldOut) and intrinsics.
  RenderCamera HeldOutCamera(int view) const;
  int iteration() const { return iteration_; }
  double train_seconds() const { return train_seconds_; }
  // Iterations run by this trainer (not counting those before a resume).
  int iterations_trained() const { return iterations_trained_; }
  Backend* backend() { return backend_.get(); }
  const std::vector<TrainingLogRow>& training_log() const { return training_log_; }
  // Held-out PSNR every --GsTrain.eval_every iterations (empty without held-out views).
  const std::vector<HeldOutEvalRow>& eval_log() const { return eval_log_; }
  // Means learning rate (extent included) at an iteration.
  double MeansLr(int iteration) const;

 private:
  int NextImage();
  // Throws (naming the last good checkpoint) when the loss or a parameter is not finite.
  void GuardFinite(double loss) const;
  // Inside TrainUntil the timings so far are passed in (the members add them up at its end).
  void WriteGoodCheckpoint(const std::string& path, double train_seconds, int iterations_trained);
  TrainingCheckpoint MakeCheckpointWith(double train_seconds, int iterations_trained) const;
  // Uploads the training and held-out images (held-out view k at index
  // train.size() + k, for the test-time pose fit) and the BA observations.
  void UploadViews();
  static std::vector<RenderCamera> CamerasOf(const TrainingScene* scene);
  // Pose learning-rate factor at an iteration (0 before pose_opt_start).
  double PoseLrScale(int iteration) const;
  // The intrinsics' factor: the poses' schedule (a 100x decay when pose_lr is 0).
  double IntrinsicsLrScale(int iteration) const;
  // `view`'s camera at its input (SfM) pose with its COLMAP camera's current intrinsics.
  RenderCamera InputPoseCamera(const TrainingView& view) const;
  // The BA term's settings at an iteration (weight 0: off).
  void SetReprojectionTerm(int iteration, TrainStepConfig* step) const;
  // Track points' learning rate at an iteration (extent included).
  double TrackPointLr(int iteration) const;
  // Mean PSNR of the held-out views at their current poses, at the active SH degree.
  double HeldOutPsnrNow() const;
  // One photometric + BA pose step of every held-out view on the frozen Gaussians.
  void HeldOutPoseSteps(int iteration);
  // Pushes the refined poses of `views` into the live training cameras.
  void ApplyPoses(const std::vector<int>& views);
  // Pushes camera `camera_index`'s refined intrinsics into every training view that uses it.
  void ApplyIntrinsics(int camera_index);

  GsTrainOptions options_;
  const TrainingScene* scene_;
  std::unique_ptr<Backend> backend_;
  std::vector<RenderCamera> cameras_;       // live training cameras (declared before strategy_: the
                                            // guided sampler keeps a pointer to it)
  std::vector<Rigid3d> held_out_poses_;     // scene->test poses (fitted by EvaluateHeldOut)
  std::unique_ptr<PoseRefiner> poses_;
  std::unique_ptr<PoseRefiner> held_out_fit_;  // held-out poses fitted during training (null: after, or none)
  std::unique_ptr<IntrinsicsRefiner> intrinsics_;
  std::map<camera_t, int> camera_index_;    // COLMAP camera -> intrinsics_ camera (training views' cameras)
  McmcStrategy strategy_;
  std::mt19937_64 rng_;
  std::vector<TrainingLogRow> training_log_;
  std::vector<HeldOutEvalRow> eval_log_;
  std::vector<int> order_;
  int order_position_ = 0;
  int iteration_ = 0;
  double train_seconds_ = 0;
  int iterations_trained_ = 0;
  int last_good_checkpoint_ = -1;
  std::string last_good_checkpoint_path_;
};

}  // namespace salientgs
