// One importance pass (issue 6): render K training views, turn each view's
// per-pixel error into phi_hi / phi_lo maps, let the backend accumulate them
// per Gaussian with the blend weights, and combine the views into scores
// (importance_scores.h). Runs on whatever backend implements
// Backend::AccumulateImportance (today: the CPU reference).
#pragma once

#include <array>
#include <random>
#include <vector>

#include "gs_trainer/render/backend.h"
#include "gs_trainer/scene/training_scene.h"
#include "gs_trainer/strategy/importance_scores.h"

namespace salientgs {

struct ImportancePassOptions {
  int num_views = 10;  // K; all training views when there are fewer
  ImportanceOptions scores;
  bool Check() const;
};

// K distinct indices in [0, num_train), uniformly without replacement, ascending.
std::vector<int> SampleImportanceViews(int num_train, int num_views, std::mt19937_64* rng);

// Scores of the backend's current Gaussians from `views` (rendered with
// `sh_degree` on `background`, against their target rgb).
ImportanceScores RunImportancePass(Backend* backend, const std::vector<const TrainingView*>& views, int sh_degree,
                                   const std::array<float, 3>& background, const ImportanceOptions& options);

}  // namespace salientgs
