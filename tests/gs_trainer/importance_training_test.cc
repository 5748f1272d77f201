// Importance-guided MCMC inside the CPU training loop: the passes
// run on schedule, their scores follow the population through relocation and
// birth, the cap holds, and training still fits the tiny scene.
#include <gtest/gtest.h>

#include <iostream>

#include "colmap_ext/util/file.h"
#include "gs_trainer/train/gs_train.h"
#include "gs_trainer/train/importance_guidance.h"
#include "gs_trainer/train/trainer.h"
#include "tests/gs_trainer/tiny_scene.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

GsTrainOptions GuidedOptions() {
  GsTrainOptions o;
  o.iterations = 300;
  o.device = BackendDevice::kCpu;
  o.cap_max = 400;
  o.refine_start = 20;
  o.refine_every = 20;
  o.refine_stop = 300;
  o.sh_degree_interval = 100;
  o.log_every = 50;
  o.checkpoint_every = 0;
  o.importance_guidance = true;
  o.pose_warmup = 100;
  o.importance_interval = 60;
  o.importance_views = 4;
  return o;
}

TEST(ImportanceGuidance, OffMeansNoSampler) {
  const testing::TinyScene tiny = testing::MakeTinyScene(6, 32, 24, 10);
  const TrainingScene scene = testing::MakeTinyTrainingScene(tiny, false);
  GsTrainOptions o;
  o.importance_guidance = false;
  EXPECT_EQ(MakeGuidedSampler(o, &scene), nullptr);
  o.importance_views = 0;
  o.importance_guidance = true;
  EXPECT_FALSE(o.Check());
}

TEST(ImportanceGuidance, PassesRunOnScheduleInTheCpuLoop) {
  const testing::TinyScene tiny = testing::MakeTinyScene();
  const TrainingScene scene = testing::MakeTinyTrainingScene(tiny, /*eval=*/true);
  const GsTrainOptions options = GuidedOptions();
  std::unique_ptr<ImportanceSampler> owned = MakeGuidedSampler(options, &scene);
  ASSERT_NE(owned, nullptr);
  ImportanceSampler* sampler = owned.get();
  GsTrainer trainer(options, &scene, CreateBackend(BackendDevice::kCpu), std::move(owned));
  trainer.Initialize();
  trainer.TrainUntil(100);
  EXPECT_EQ(sampler->num_refreshes(), 0);  // before the warm-up ends: opacity sampling
  EXPECT_FALSE(sampler->HasScores());
  trainer.TrainUntil(300);
  // Refine iterations 100, 120, ..., 280; passes at 100, 160, 220, 280.
  EXPECT_EQ(sampler->num_refreshes(), 4);
  const int64_t count = trainer.backend()->Count();
  ASSERT_TRUE(sampler->HasScores());
  EXPECT_EQ(static_cast<int64_t>(sampler->scores().importance.size()), count);
  EXPECT_LE(count, options.cap_max);
  float max_imp = 0, max_red = 0;
  for (float s : sampler->scores().importance) {
    EXPECT_GE(s, 0.f);
    EXPECT_LE(s, 100.f + 1e-3f);
    max_imp = std::max(max_imp, s);
  }
  for (float r : sampler->scores().redundancy) {
    EXPECT_GE(r, 0.f);
    EXPECT_LE(r, 1.f);
    max_red = std::max(max_red, r);
  }
  EXPECT_GT(max_imp, 0.f);  // some Gaussians sit on high-error pixels
  EXPECT_EQ(trainer.backend()->CountNonFinite(), 0);
  double psnr = 0;
  for (const ViewMetrics& m : trainer.Evaluate(scene.test, "")) psnr += m.psnr / scene.test.size();
  std::cout << "guided: " << count << " Gaussians, held-out PSNR " << psnr << " dB, max importance " << max_imp
            << ", max redundancy " << max_red << std::endl;
  EXPECT_GT(psnr, 20.0);
}

TEST(ImportanceGuidance, GsTrainCommandRunsGuidedOnTheCpu) {
  const testing::TinyScene tiny = testing::MakeTinyScene(9, 48, 32, 12, 5);
  testing::TempDir dir;
  testing::WriteTinyScene(tiny, dir.path());
  GsTrainOptions options = GuidedOptions();
  options.iterations = 140;
  options.eval = true;
  options.save_renders = false;
  const std::string out = dir.File("gs");
  const TrainingReport report = RunGsTrainImpl(dir.File("images"), dir.File("sparse"), out, options);
  EXPECT_EQ(report.iterations, 140);
  EXPECT_LE(report.num_gaussians, options.cap_max);
  EXPECT_TRUE(ExistsFile(JoinPaths(out, "point_cloud.ply")));
}

}  // namespace
}  // namespace salientgs
