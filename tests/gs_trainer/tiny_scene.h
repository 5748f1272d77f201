// A tiny synthetic scene for the trainer's CPU tests: a few coloured 3D
// Gaussians rendered by the CPU reference as ground truth from cameras on a
// ring, plus noisy sparse points for initialisation, as a TrainingScene and as
// a COLMAP model.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/io/reconstruction.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/scene/training_scene.h"

namespace salientgs {
namespace testing {

struct TinyScene {
  GaussianParams ground_truth;
  Reconstruction reconstruction;  // PINHOLE camera 1, images "view_XX.png", noisy points
  std::vector<std::vector<float>> images;  // per image id - 1, rgb [H*W*3]
  int width = 64, height = 48;
};

TinyScene MakeTinyScene(int num_views = 12, int width = 64, int height = 48, int num_gaussians = 30,
                        int seed = 1);

// The TrainingScene of a TinyScene (no disk), split as --GsTrain.eval would.
TrainingScene MakeTinyTrainingScene(const TinyScene& tiny, bool eval);

// Writes images/ (PNG) and sparse/ (text model) under `dir`.
void WriteTinyScene(const TinyScene& tiny, const std::string& dir);

}  // namespace testing
}  // namespace salientgs
