// Training views of the product's ray-cast synthetic scene (colmap_ext/synthetic) without disk:
// each rendered image with its camera and pose taken from `model` (the ground truth, or a copy
// with perturbed poses), as gs_train would load them.
#pragma once

#include <vector>

#include "colmap_ext/synthetic/synthetic_scene.h"
#include "gs_trainer/scene/training_scene.h"

namespace salientgs {
namespace testing {

// View i of `synth` is image i + 1 of `model`.
inline std::vector<TrainingView> SyntheticTrainingViews(const SyntheticScene& synth, const Reconstruction& model,
                                                        const SceneLoadOptions& load) {
  std::vector<TrainingView> views;
  for (size_t i = 0; i < synth.views.size(); ++i) {
    const Image& image = model.GetImage(static_cast<image_t>(i + 1));
    Bitmap bmp;
    bmp.width = synth.views[i].width;
    bmp.height = synth.views[i].height;
    bmp.channels = 3;
    bmp.data = synth.views[i].rgb;
    views.push_back(MakeTrainingView(model.GetCamera(image.camera_id), image, bmp, load));
  }
  return views;
}

}  // namespace testing
}  // namespace salientgs
