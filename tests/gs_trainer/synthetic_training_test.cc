// Training on the product's ray-cast synthetic scene (textured ground, boxes,
// a cylinder; colmap_ext/synthetic) at 64x48, initialised from its GT points:
// held-out PSNR must rise well above the initial model's (the margin leaves
// room for thread-count effects; measured numbers are printed).
#include <gtest/gtest.h>

#include <iostream>

#include "colmap_ext/synthetic/synthetic_scene.h"
#include "gs_trainer/train/trainer.h"
#include "tests/gs_trainer/synthetic_views.h"

namespace salientgs {
namespace {

TEST(SyntheticTraining, RaisesHeldOutPsnrOnTheRayCastScene) {
  SyntheticSceneOptions so;
  so.num_views = 17;
  so.width = 64;
  so.height = 48;
  so.num_points = 1500;
  // Cameras look steeply down so every pixel sees textured ground or objects:
  // sparse points cannot initialise a sky, and 300 iterations cannot grow one.
  so.ring_radius = 3.0;
  so.camera_height = 5.0;
  so.height_variation = 0.2;
  so.seed = 2;
  const SyntheticScene synth = SynthesizeScene(so);

  SceneLoadOptions load;
  load.eval = true;
  const std::vector<TrainingView> views = testing::SyntheticTrainingViews(synth, synth.ground_truth, load);
  const TrainingScene scene = AssembleTrainingScene(synth.ground_truth, views, load);
  ASSERT_EQ(scene.test.size(), 3u);  // views 0, 8, 16
  ASSERT_GT(scene.points.size(), 200u);

  GsTrainOptions options;
  options.device = BackendDevice::kCpu;
  options.iterations = 300;
  options.cap_max = 4000;
  options.refine_start = 50;
  options.refine_every = 50;
  options.refine_stop = 300;
  options.sh_degree_interval = 100;
  options.log_every = 50;
  GsTrainer trainer(options, &scene, CreateBackend(BackendDevice::kCpu));
  trainer.Initialize();
  auto mean_psnr = [&]() {
    double s = 0;
    for (const ViewMetrics& m : trainer.Evaluate(scene.test, "")) s += m.psnr;
    return s / scene.test.size();
  };
  const double before = mean_psnr();
  trainer.TrainUntil(options.iterations);
  const double after = mean_psnr();
  std::cout << "synthetic scene held-out PSNR " << before << " -> " << after << " dB, "
            << trainer.backend()->Count() << " Gaussians" << std::endl;
  EXPECT_GT(after, before + 3.0);
}

}  // namespace
}  // namespace salientgs
