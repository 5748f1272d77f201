// One importance pass: render K training views, turn each view's per-pixel
// error into phi_hi / phi_lo maps, let the backend attribute them to the
// Gaussians that composite each pixel, and combine the views into scores
// (importance_scores.h). Runs on whatever backend implements
// Backend::AccumulateImportance (CPU reference and CUDA).
#pragma once

#include <array>
#include <random>
#include <vector>

#include "gs_trainer/render/backend.h"
#include "gs_trainer/scene/training_scene.h"
#include "gs_trainer/strategy/importance_scores.h"

namespace salientgs {

// One view of a pass: the camera to render (the live, pose-refined one) and its target image.
struct ImportanceView {
  RenderCamera camera;
  const std::vector<float>* rgb = nullptr;  // [H*W*3]
};

// K distinct indices in [0, num_train), uniformly without replacement, ascending.
std::vector<int> SampleImportanceViews(int num_train, int num_views, std::mt19937_64* rng);

// Scores of the backend's current Gaussians from `views` (rendered with
// `sh_degree` on `background`, against their target rgb).
ImportanceScores RunImportancePass(Backend* backend, const std::vector<ImportanceView>& views, int sh_degree,
                                   const std::array<float, 3>& background, const ImportanceOptions& options);

}  // namespace salientgs
