// The training loop of gs_train (gsplat order, gaussian_splatting.md §14.1):
// pick an image, set the SH degree, TrainStep (render + loss + backward),
// Adam, MCMC refine when due, SGLD noise. Checkpoints, the NaN/Inf guard and
// the progress line live here; the math lives in the backend.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "gs_trainer/io/checkpoint.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/scene/training_scene.h"
#include "gs_trainer/strategy/mcmc_strategy.h"
#include "gs_trainer/train/gs_train_options.h"
#include "gs_trainer/train/metrics.h"

namespace salientgs {

class GsTrainer {
 public:
  // `scene` must outlive the trainer. `sampler` null = the opacity sampler.
  GsTrainer(const GsTrainOptions& options, const TrainingScene* scene, std::unique_ptr<Backend> backend,
            std::unique_ptr<GaussianSampler> sampler = nullptr);

  // Fresh start: Gaussians from the scene's points (or random), images uploaded.
  void Initialize();
  // Continue from a checkpoint (instead of Initialize).
  void Restore(const TrainingCheckpoint& checkpoint);
  TrainingCheckpoint MakeCheckpoint() const;

  // Runs iterations up to (excluding) `until` (<= options.iterations). When
  // `checkpoint_path` is set, writes a checkpoint every checkpoint_every
  // iterations. Throws salientgs::Error when the loss or the parameters
  // become non-finite, naming the last good checkpoint.
  void TrainUntil(int until, const std::string& checkpoint_path = "");

  // Renders `views` with the full SH degree and scores them; when
  // `render_dir` is set, writes <stem>.png = render beside ground truth.
  std::vector<ViewMetrics> Evaluate(const std::vector<TrainingView>& views, const std::string& render_dir);

  int iteration() const { return iteration_; }
  double train_seconds() const { return train_seconds_; }
  // Iterations run by this trainer (not counting those before a resume).
  int iterations_trained() const { return iterations_trained_; }
  Backend* backend() { return backend_.get(); }
  const std::vector<TrainingLogRow>& training_log() const { return training_log_; }
  // Means learning rate (extent included) at an iteration.
  double MeansLr(int iteration) const;

 private:
  int NextImage();
  // Throws (naming the last good checkpoint) when the loss or a parameter is not finite.
  void GuardFinite(double loss) const;
  void WriteGoodCheckpoint(const std::string& path);

  GsTrainOptions options_;
  const TrainingScene* scene_;
  std::unique_ptr<Backend> backend_;
  McmcStrategy strategy_;
  std::mt19937_64 rng_;
  std::vector<TrainingLogRow> training_log_;
  std::vector<int> order_;
  int order_position_ = 0;
  int iteration_ = 0;
  double train_seconds_ = 0;
  int iterations_trained_ = 0;
  int last_good_checkpoint_ = -1;
  std::string last_good_checkpoint_path_;
};

}  // namespace salientgs
