// Builds the importance-guided sampler of a training run from its options:
// an ImportanceSampler whose scores are refreshed by an
// importance pass over K sampled training views every importance_interval
// iterations from pose_warmup on. Pass the result to GsTrainer.
#pragma once

#include <memory>

#include "gs_trainer/scene/training_scene.h"
#include "gs_trainer/strategy/importance_sampler.h"
#include "gs_trainer/train/gs_train_options.h"

namespace salientgs {

// Null when --GsTrain.importance_guidance is off (GsTrainer then uses the
// opacity sampler). `scene` must outlive the sampler. Scores are not part of
// checkpoints: after a resume the opacity weights apply until the next pass.
// The pass renders `cameras` (the trainer's live, pose-refined training
// cameras, index-aligned with scene->train; null: the scene's own), so its
// error maps are those of the poses being trained.
std::unique_ptr<ImportanceSampler> MakeGuidedSampler(const GsTrainOptions& options, const TrainingScene* scene,
                                                     const std::vector<RenderCamera>* cameras = nullptr);

}  // namespace salientgs
