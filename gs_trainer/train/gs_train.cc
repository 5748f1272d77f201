#include "gs_trainer/train/gs_train.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"
#include "gs_trainer/io/checkpoint.h"
#include "gs_trainer/io/ply_io.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/train/trainer.h"

namespace salientgs {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

PoseRefinementSummary SummarizePoseRefinement(const GsTrainer& trainer, const TrainingScene& scene) {
  PoseRefinementSummary s;
  const PoseRefiner* poses = trainer.pose_refiner();
  if (poses == nullptr) return s;
  s.enabled = true;
  s.num_views = poses->NumViews();
  std::vector<double> rot, center;
  for (int i = 0; i < poses->NumViews(); ++i) {
    rot.push_back(poses->RotationChangeDeg(i));
    center.push_back(poses->CenterChange(i));
  }
  s.median_rotation_change_deg = Median(rot);
  s.max_rotation_change_deg = *std::max_element(rot.begin(), rot.end());
  s.median_center_change = Median(center);
  s.max_center_change = *std::max_element(center.begin(), center.end());
  // Mean reprojection distance through the final poses and track points.
  const std::vector<Eigen::Vector3d> points = trainer.TrackPoints();
  std::vector<double> moved;
  for (size_t i = 0; i < points.size(); ++i) moved.push_back((points[i] - scene.points[i]).norm());
  s.median_track_point_change = Median(moved);
  s.max_track_point_change = moved.empty() ? 0 : *std::max_element(moved.begin(), moved.end());
  double sum = 0;
  size_t count = 0;
  for (size_t i = 0; i < scene.train.size(); ++i) {
    const Rigid3d pose = trainer.TrainingPose(static_cast<int>(i));
    const RenderCamera& cam = trainer.training_cameras()[i];
    for (const ReprojectionObservation& o : scene.train[i].observations) {
      const Eigen::Vector3d p = pose * points[o.point];
      if (p.z() <= cam.near_plane) continue;
      sum += std::hypot(cam.fx * p.x() / p.z() + cam.cx - o.x, cam.fy * p.y() / p.z() + cam.cy - o.y);
      ++count;
    }
  }
  s.final_reprojection_error = count > 0 ? sum / count : 0;
  return s;
}

// The refined intrinsics of every camera of the training views, in the input
// model's pixels: its double-precision values with the refiner's correction
// (focal scale; principal-point offset times `downscale`) applied, so a camera
// that did not move keeps its exact values.
std::vector<IntrinsicsChange> SummarizeIntrinsics(const GsTrainer& trainer, const TrainingScene& scene,
                                                  const Reconstruction& input, int downscale) {
  std::vector<IntrinsicsChange> out;
  const IntrinsicsRefiner* refiner = trainer.intrinsics_refiner();
  if (refiner == nullptr) return out;
  std::vector<bool> done(refiner->NumCameras(), false);
  for (int v = 0; v < refiner->NumViews(); ++v) {
    const int c = refiner->CameraOfView(v);
    if (done[c]) continue;
    done[c] = true;
    const PinholeIntrinsics a = refiner->InitialIntrinsics(c), b = refiner->Intrinsics(c);
    const Camera& camera = input.GetCamera(scene.train[v].camera_id);
    const double focal_scale = 0.5 * (b.fx / a.fx + b.fy / a.fy);  // one scale for both
    IntrinsicsChange k;
    k.camera_id = camera.camera_id;
    k.fx_before = camera.FocalLengthX();
    k.fx_after = k.fx_before * focal_scale;
    k.fy_before = camera.FocalLengthY();
    k.fy_after = k.fy_before * focal_scale;
    k.cx_before = camera.PrincipalPointX();
    k.cx_after = k.cx_before + (b.cx - a.cx) * downscale;
    k.cy_before = camera.PrincipalPointY();
    k.cy_after = k.cy_before + (b.cy - a.cy) * downscale;
    out.push_back(k);
  }
  return out;
}

// <output>/sparse/0: the input model with every trained view's refined pose,
// every held-out view's fitted pose, the refined intrinsics and the track
// points (refined when --GsTrain.ba_points free).
void WriteRefinedModel(const std::string& sparse_dir, const Reconstruction& input, const TrainingScene& scene,
                       const GsTrainer& trainer, const std::vector<IntrinsicsChange>& intrinsics) {
  Reconstruction refined = input;
  for (const IntrinsicsChange& k : intrinsics) {
    Camera& camera = refined.GetCamera(k.camera_id);
    if (camera.model_id == CameraModelId::kSimplePinhole) {
      camera.params = {k.fx_after, k.cx_after, k.cy_after};  // fx = fy (one scale for both)
    } else {
      THROW_CHECK(camera.model_id == CameraModelId::kPinhole);
      camera.params = {k.fx_after, k.fy_after, k.cx_after, k.cy_after};
    }
  }
  // A pose that did not move keeps the input's double-precision value (the trainer's went through float).
  auto write_pose = [&](const TrainingView& view, const Rigid3d& pose) {
    if (pose.ToMatrix() != PoseOf(view.camera).ToMatrix()) refined.GetImage(view.image_id).cam_from_world = pose;
  };
  for (size_t i = 0; i < scene.train.size(); ++i) write_pose(scene.train[i], trainer.TrainingPose(static_cast<int>(i)));
  for (size_t k = 0; k < scene.test.size(); ++k) write_pose(scene.test[k], trainer.HeldOutPose(static_cast<int>(k)));
  const std::vector<Eigen::Vector3d> points = trainer.TrackPoints();
  for (size_t i = 0; i < points.size(); ++i) refined.GetPoint3D(scene.point_ids[i]).xyz = points[i];
  CreateDirIfNotExists(sparse_dir);
  WriteModelAtomically(JoinPaths(sparse_dir, "0"), refined);
}

}  // namespace

std::string GsTrainWorkPath(const std::string& output_path) {
  std::string clean = output_path;
  while (clean.size() > 1 && clean.back() == '/') clean.pop_back();
  return clean + ".partial";
}

TrainingReport RunGsTrainImpl(const std::string& image_path, const std::string& input_path,
                              const std::string& output_path, const GsTrainOptions& options,
                              const std::function<void(const std::string& dir)>& write_settings) {
  if (!options.Check()) THROW_ERROR("invalid --GsTrain options (see the log above)");
  Timer total;
  RequireDir(input_path, "--input_path");
  if (ExistsFile(output_path)) THROW_ERROR("--output_path " << output_path << " is a file, not a folder");
  const Reconstruction reconstruction = ReadModel(input_path);
  SceneLoadOptions load;
  load.downscale = options.downscale;
  load.eval = options.eval;
  load.test_every = options.test_every;
  load.background = options.BackgroundColor();
  const TrainingScene scene = LoadTrainingScene(reconstruction, image_path, load);

  // Every input is read: from here on the run writes, but only into its working folder.
  const std::string work = GsTrainWorkPath(output_path);
  const std::string checkpoint_path = JoinPaths(work, "checkpoint");
  std::string resume_from;
  if (options.resume) {
    const std::string finished = JoinPaths(output_path, "checkpoint");
    resume_from = ExistsFile(checkpoint_path) ? checkpoint_path : ExistsFile(finished) ? finished : "";
    if (resume_from.empty()) {
      THROW_ERROR("--GsTrain.resume 1: there is no checkpoint to resume, neither an interrupted run's ("
                  << checkpoint_path << ") nor a finished one's (" << finished << ")");
    }
  }
  std::unique_ptr<Backend> backend = CreateBackend(options.device);
  GsTrainer trainer(options, &scene, std::move(backend));
  if (options.resume) {
    try {
      trainer.Restore(ReadCheckpoint(resume_from));
    } catch (const Error& e) {
      THROW_ERROR("Cannot resume from " << resume_from << ": " << e.what());
    }
    LOG(INFO) << "Resuming from " << resume_from;
  } else {
    if (ExistsDir(work)) LOG(WARNING) << "Replacing the unfinished run in " << work << " (--GsTrain.resume 1 continues one)";
    std::filesystem::remove_all(work);
    trainer.Initialize();
  }
  CreateDirIfNotExists(work);
  if (write_settings) write_settings(work);
  LOG(INFO) << "Training " << options.iterations << " iterations on " << trainer.backend()->Name() << " in " << work;
  trainer.TrainUntil(options.iterations, checkpoint_path);

  GaussianParams params;
  trainer.backend()->ReadParameters(&params);
  WriteGaussianPly(JoinPaths(work, "point_cloud.ply"), params);

  TrainingReport report;
  report.device = trainer.backend()->Name();
  report.iterations = trainer.iteration();
  report.num_gaussians = trainer.backend()->Count();
  report.train_seconds = trainer.train_seconds();
  report.iterations_per_second = trainer.iterations_trained() / std::max(1e-9, trainer.train_seconds());
  report.peak_gpu_memory_bytes = trainer.backend()->PeakDeviceMemoryBytes();
  const bool held_out = !scene.test.empty();
  report.split = held_out ? "test" : "train";
  const std::string render_dir = JoinPaths(work, "renders");
  if (held_out && options.save_renders) {
    WriteDirAtomically(render_dir, [&](const std::string& tmp) { report.views = trainer.EvaluateHeldOut(tmp); });
  } else if (held_out) {
    report.views = trainer.EvaluateHeldOut("");
  } else {
    report.views = trainer.Evaluate(scene.train, "");
  }
  report.poses = SummarizePoseRefinement(trainer, scene);
  report.intrinsics = SummarizeIntrinsics(trainer, scene, reconstruction, options.downscale);
  for (const IntrinsicsChange& k : report.intrinsics)
    LOG(INFO) << "Camera " << k.camera_id << ": focal " << k.fx_before << " -> " << k.fx_after << ", principal point ("
              << k.cx_before << ", " << k.cy_before << ") -> (" << k.cx_after << ", " << k.cy_after << ")";
  WriteRefinedModel(JoinPaths(work, "sparse"), reconstruction, scene, trainer, report.intrinsics);
  WriteTrainingLogCsv(JoinPaths(work, "training_log.csv"), trainer.training_log());
  if (!trainer.eval_log().empty()) WriteEvalLogCsv(JoinPaths(work, "eval_log.csv"), trainer.eval_log());
  WriteMetricsJson(JoinPaths(work, "metrics.json"), report);  // last: its presence marks a finished run
  MoveDirIntoPlace(work, output_path);
  LOG(INFO) << "gs_train done in " << total.ElapsedSeconds() << " s: " << report.num_gaussians << " Gaussians, "
            << report.iterations << " iterations in " << report.train_seconds << " s ("
            << report.iterations_per_second << " it/s), " << report.split << " PSNR " << report.MeanPsnr()
            << " dB, SSIM " << report.MeanSsim() << " over " << report.views.size() << " views"
            << (std::isfinite(report.MeanPsnrPoseFit())
                    ? " (after the held-out pose fit: " + std::to_string(report.MeanPsnrPoseFit()) + " dB)"
                    : std::string())
            << (report.peak_gpu_memory_bytes > 0
                    ? ", peak GPU memory " + std::to_string(report.peak_gpu_memory_bytes / (1 << 20)) + " MiB"
                    : std::string());
  return report;
}

}  // namespace salientgs
