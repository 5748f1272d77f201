#include "gs_trainer/train/gs_train.h"

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"
#include "gs_trainer/io/checkpoint.h"
#include "gs_trainer/io/ply_io.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/train/importance_guidance.h"
#include "gs_trainer/train/trainer.h"

namespace salientgs {

TrainingReport RunGsTrainImpl(const std::string& image_path, const std::string& input_path,
                              const std::string& output_path, const GsTrainOptions& options) {
  if (!options.Check()) THROW_ERROR("invalid --GsTrain options (see the log above)");
  Timer total;
  RequireDir(input_path, "--input_path");
  const Reconstruction reconstruction = ReadModel(input_path);
  SceneLoadOptions load;
  load.downscale = options.downscale;
  load.eval = options.eval;
  load.test_every = options.test_every;
  load.background = options.BackgroundColor();
  const TrainingScene scene = LoadTrainingScene(reconstruction, image_path, load);

  CreateDirIfNotExists(output_path);
  const std::string checkpoint_path = JoinPaths(output_path, "checkpoint");
  std::unique_ptr<Backend> backend = CreateBackend(options.device);
  if (options.importance_guidance && !backend->SupportsImportanceAccumulation()) {
    THROW_ERROR("--GsTrain.importance_guidance needs importance accumulation, which the "
                << backend->Name() << " backend does not implement yet; use --GsTrain.device cpu");
  }
  GsTrainer trainer(options, &scene, std::move(backend), MakeGuidedSampler(options, &scene));
  if (options.resume) {
    trainer.Restore(ReadCheckpoint(checkpoint_path));
  } else {
    trainer.Initialize();
  }
  LOG(INFO) << "Training " << options.iterations << " iterations on " << trainer.backend()->Name();
  trainer.TrainUntil(options.iterations, checkpoint_path);

  GaussianParams params;
  trainer.backend()->ReadParameters(&params);
  WriteGaussianPly(JoinPaths(output_path, "point_cloud.ply"), params);

  TrainingReport report;
  report.device = trainer.backend()->Name();
  report.iterations = trainer.iteration();
  report.num_gaussians = trainer.backend()->Count();
  report.train_seconds = trainer.train_seconds();
  report.iterations_per_second = trainer.iterations_trained() / std::max(1e-9, trainer.train_seconds());
  report.peak_gpu_memory_bytes = trainer.backend()->PeakDeviceMemoryBytes();
  const bool held_out = !scene.test.empty();
  report.split = held_out ? "test" : "train";
  const std::string render_dir = JoinPaths(output_path, "renders");
  if (held_out && options.save_renders) {
    WriteDirAtomically(render_dir, [&](const std::string& tmp) { report.views = trainer.Evaluate(scene.test, tmp); });
  } else {
    report.views = trainer.Evaluate(held_out ? scene.test : scene.train, "");
  }
  WriteMetricsJson(JoinPaths(output_path, "metrics.json"), report);
  WriteTrainingLogCsv(JoinPaths(output_path, "training_log.csv"), trainer.training_log());
  LOG(INFO) << "gs_train done in " << total.ElapsedSeconds() << " s: " << report.num_gaussians << " Gaussians, "
            << report.iterations << " iterations in " << report.train_seconds << " s ("
            << report.iterations_per_second << " it/s), " << report.split << " PSNR " << report.MeanPsnr()
            << " dB, SSIM " << report.MeanSsim() << " over " << report.views.size() << " views"
            << (report.peak_gpu_memory_bytes > 0
                    ? ", peak GPU memory " + std::to_string(report.peak_gpu_memory_bytes / (1 << 20)) + " MiB"
                    : std::string());
  return report;
}

}  // namespace salientgs
