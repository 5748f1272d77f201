// End-to-end CPU training on a tiny synthetic scene: held-out PSNR must rise,
// resume must reproduce the uninterrupted run exactly, and the command-level
// entry point must write its outputs and reject bad input.
#include <gtest/gtest.h>

#include <fcntl.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <iostream>
#include <limits>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/subprocess.h"
#include "gs_trainer/io/ply_io.h"
#include "gs_trainer/scene/gaussian_init.h"
#include "gs_trainer/train/gs_train.h"
#include "gs_trainer/train/trainer.h"
#include "tests/gs_trainer/tiny_scene.h"
#include "colmap_ext/util/json.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

GsTrainOptions TinyOptions(int iterations) {
  GsTrainOptions o;
  o.iterations = iterations;
  o.device = BackendDevice::kCpu;
  o.cap_max = 3000;
  o.refine_start = 50;
  o.refine_every = 50;
  o.refine_stop = std::max(iterations, o.refine_start);
  o.sh_degree_interval = 100;
  o.log_every = 50;
  o.checkpoint_every = 0;
  o.pose_opt_start = 20;  // short runs: let pose refinement (and its checkpoint state) take part
  o.test_pose_steps = 20;
  return o;
}

double MeanPsnr(const std::vector<ViewMetrics>& m) {
  double s = 0;
  for (const auto& v : m) s += v.psnr;
  return s / m.size();
}

TEST(Training, RaisesHeldOutPsnr) {
  const testing::TinyScene tiny = testing::MakeTinyScene();
  const TrainingScene scene = testing::MakeTinyTrainingScene(tiny, /*eval=*/true);
  ASSERT_EQ(scene.test.size(), 2u);
  GsTrainer trainer(TinyOptions(400), &scene, CreateBackend(BackendDevice::kCpu));
  trainer.Initialize();
  const double before = MeanPsnr(trainer.Evaluate(scene.test, ""));
  trainer.TrainUntil(400);
  const double after = MeanPsnr(trainer.Evaluate(scene.test, ""));
  const int64_t count = trainer.backend()->Count();
  std::cout << "held-out PSNR " << before << " -> " << after << " dB, " << count << " Gaussians" << std::endl;
  EXPECT_GT(after, before + 6.0);
  EXPECT_GT(count, 120);  // births happened
  EXPECT_LE(count, 3000);
}

TEST(Training, EvalLogFollowsTheHeldOutPsnr) {
  const testing::TinyScene tiny = testing::MakeTinyScene();
  const TrainingScene scene = testing::MakeTinyTrainingScene(tiny, /*eval=*/true);
  GsTrainOptions options = TinyOptions(300);
  options.eval_every = 100;
  options.pose_opt = false;  // held-out views stay at their SfM poses, as Evaluate renders them
  options.sh_degree = 0;     // and at Evaluate's SH degree
  GsTrainer trainer(options, &scene, CreateBackend(BackendDevice::kCpu));
  trainer.Initialize();
  trainer.TrainUntil(300);
  const std::vector<HeldOutEvalRow>& log = trainer.eval_log();
  ASSERT_EQ(log.size(), 3u);
  for (size_t i = 0; i < log.size(); ++i) EXPECT_EQ(log[i].iteration, 100 * static_cast<int>(i + 1));
  EXPECT_GT(log.back().mean_psnr, log.front().mean_psnr);
  EXPECT_NEAR(log.back().mean_psnr, MeanPsnr(trainer.Evaluate(scene.test, "")), 1e-6);
  EXPECT_EQ(log.back().num_gaussians, static_cast<int64_t>(trainer.backend()->Count()));
}

// Without pose refinement the released protocol fits no held-out pose: `during` then means
// no fit at all (not a silent switch to the fit after training).
TEST(Training, NoHeldOutFitWithoutPoseRefinementDuring) {
  const testing::TinyScene tiny = testing::MakeTinyScene(9, 48, 32, 12, 3);
  const TrainingScene scene = testing::MakeTinyTrainingScene(tiny, /*eval=*/true);
  GsTrainOptions options = TinyOptions(30);
  options.pose_opt = false;
  ASSERT_EQ(options.test_pose_fit, HeldOutPoseFit::kDuring);
  ASSERT_GT(options.test_pose_steps, 0);
  GsTrainer trainer(options, &scene, CreateBackend(BackendDevice::kCpu));
  trainer.Initialize();
  trainer.TrainUntil(30);
  const std::vector<ViewMetrics> m = trainer.EvaluateHeldOut("");
  ASSERT_EQ(m.size(), 2u);
  for (const ViewMetrics& v : m) EXPECT_TRUE(std::isnan(v.psnr_pose_fit)) << v.name;
  // The fit after training does run when asked for, and leaves the gauge (view 0) where it was.
  options.test_pose_fit = HeldOutPoseFit::kAfter;
  GsTrainer after(options, &scene, CreateBackend(BackendDevice::kCpu));
  after.Initialize();
  after.TrainUntil(30);
  const std::vector<ViewMetrics> fitted = after.EvaluateHeldOut("");
  for (const ViewMetrics& v : fitted) EXPECT_TRUE(std::isfinite(v.psnr_pose_fit)) << v.name;
  EXPECT_EQ(fitted[0].pose_fit_rotation_deg, 0.0);
  EXPECT_GT(fitted[1].pose_fit_rotation_deg, 0.0);
}

TEST(Training, ResumeReproducesTheUninterruptedRun) {
  const testing::TinyScene tiny = testing::MakeTinyScene(6, 48, 32, 12, 3);
  const TrainingScene scene = testing::MakeTinyTrainingScene(tiny, false);
  GsTrainOptions options = TinyOptions(120);
  options.refine_start = 30;
  options.refine_every = 30;
  options.intrinsics_opt = true;  // its state is checkpointed too
  testing::TempDir dir;
  const std::string ckpt = dir.File("checkpoint");

  GsTrainer a(options, &scene, CreateBackend(BackendDevice::kCpu));
  a.Initialize();
  a.TrainUntil(60, ckpt);
  WriteCheckpoint(ckpt, a.MakeCheckpoint());
  a.TrainUntil(120);
  GaussianParams pa;
  a.backend()->ReadParameters(&pa);

  GsTrainer b(options, &scene, CreateBackend(BackendDevice::kCpu));
  b.Restore(ReadCheckpoint(ckpt));
  EXPECT_EQ(b.iteration(), 60);
  b.TrainUntil(120);
  GaussianParams pb;
  b.backend()->ReadParameters(&pb);
  ASSERT_EQ(pa.Size(), pb.Size());
  EXPECT_EQ(pa.means, pb.means);
  EXPECT_EQ(pa.log_scales, pb.log_scales);
  EXPECT_EQ(pa.quats, pb.quats);
  EXPECT_EQ(pa.opacity_logits, pb.opacity_logits);
  EXPECT_EQ(pa.sh, pb.sh);
  OptimizerState sa, sb;
  a.backend()->ReadOptimizerState(&sa);
  b.backend()->ReadOptimizerState(&sb);
  EXPECT_EQ(sa.steps, sb.steps);
  EXPECT_EQ(sa.m.means, sb.m.means);
  EXPECT_EQ(sa.v.sh, sb.v.sh);
  ASSERT_NE(a.intrinsics_refiner(), nullptr);
  EXPECT_EQ(a.intrinsics_refiner()->State(), b.intrinsics_refiner()->State());
  EXPECT_NE(a.intrinsics_refiner()->Intrinsics(0).cx, a.intrinsics_refiner()->InitialIntrinsics(0).cx);
  EXPECT_EQ(a.training_cameras()[1].cx, b.training_cameras()[1].cx);
}

// Forwards to the CPU backend and poisons one parameter after `poison_after` Adam steps.
class PoisoningBackend : public Backend {
 public:
  explicit PoisoningBackend(int poison_after) : inner_(CreateCpuBackend(false)), poison_after_(poison_after) {}
  std::string Name() const override { return inner_->Name(); }
  void Initialize(const GaussianParams& p, int64_t c) override { inner_->Initialize(p, c); }
  void SetTrainingImages(const std::vector<RenderCamera>& c, const std::vector<const float*>& i) override {
    inner_->SetTrainingImages(c, i);
  }
  void SetTrainingCamera(int i, const RenderCamera& c) override { inner_->SetTrainingCamera(i, c); }
  void SetTrainingObservations(const std::vector<std::vector<ReprojectionObservation>>& o) override {
    inner_->SetTrainingObservations(o);
  }
  void SetTrackPoints(const std::vector<float>& xyz) override { inner_->SetTrackPoints(xyz); }
  void TrackPointAdamStep(const TrackPointAdamConfig& c) override { inner_->TrackPointAdamStep(c); }
  void ReadTrackPointState(TrackPointState* s) const override { inner_->ReadTrackPointState(s); }
  void WriteTrackPointState(const TrackPointState& s) override { inner_->WriteTrackPointState(s); }
  void TrainStep(const TrainStepConfig& c) override { inner_->TrainStep(c); }
  void AdamStep(const AdamConfig& c) override {
    inner_->AdamStep(c);
    if (++steps_ == poison_after_) {
      GaussianParams p;
      inner_->ReadParameters(&p);
      OptimizerState s;
      inner_->ReadOptimizerState(&s);
      p.means[0] = std::numeric_limits<float>::quiet_NaN();
      inner_->Initialize(p, inner_->Capacity());
      inner_->WriteOptimizerState(s);
    }
  }
  void AddPositionNoise(const NoiseConfig& c) override { inner_->AddPositionNoise(c); }
  void ApplyPopulationUpdate(const PopulationUpdate& u) override { inner_->ApplyPopulationUpdate(u); }
  int64_t Count() const override { return inner_->Count(); }
  int64_t Capacity() const override { return inner_->Capacity(); }
  StepStats LastStepStats() const override { return inner_->LastStepStats(); }
  void ReadOpacities(std::vector<float>* o) const override { inner_->ReadOpacities(o); }
  void ReadParameters(GaussianParams* p) const override { inner_->ReadParameters(p); }
  void ReadGradients(GaussianParams* g) const override { inner_->ReadGradients(g); }
  CameraGradient ReadCameraGradient() const override { return inner_->ReadCameraGradient(); }
  void ReadOptimizerState(OptimizerState* s) const override { inner_->ReadOptimizerState(s); }
  void WriteOptimizerState(const OptimizerState& s) override { inner_->WriteOptimizerState(s); }
  int64_t CountNonFinite() const override { return inner_->CountNonFinite(); }
  void Render(const RenderCamera& c, int d, const std::array<float, 3>& b, RenderOutput* o) override {
    inner_->Render(c, d, b, o);
  }
  void RenderBackward(const RenderCamera& c, int d, const std::array<float, 3>& b, const float* vr,
                      const float* va) override {
    inner_->RenderBackward(c, d, b, vr, va);
  }
  void AccumulateImportance(const RenderCamera& c, int d, const std::array<float, 3>& b, const float* hi,
                            const float* lo, ImportanceAttribution a, ViewAccumulation* out) override {
    inner_->AccumulateImportance(c, d, b, hi, lo, a, out);
  }
  int64_t PeakDeviceMemoryBytes() const override { return 0; }

 private:
  std::unique_ptr<Backend> inner_;
  int poison_after_;
  int steps_ = 0;
};

// The released protocol's state: held-out poses fitted during training, free track points
// and importance scores reused between passes all survive a checkpoint bit for bit, with the
// intrinsics fixed or refined (the held-out fit must then see the current intrinsics, not the
// ones of its last upload, or a resumed run, which uploads them all afresh, differs).
void ExpectResumeReproducesHeldOutFit(bool intrinsics_opt) {
  const testing::TinyScene tiny = testing::MakeTinyScene(9, 48, 32, 12, 3);
  const TrainingScene scene = testing::MakeTinyTrainingScene(tiny, /*eval=*/true);
  ASSERT_EQ(scene.test.size(), 2u);
  const int n_train = static_cast<int>(scene.train.size());
  GsTrainOptions options = TinyOptions(6 * n_train);
  options.refine_start = 10;
  options.refine_every = 10;
  options.pose_warmup = 20;  // importance passes at 20, 40, ...
  options.importance_interval = 20;
  options.importance_views = 2;
  options.intrinsics_opt = intrinsics_opt;
  ASSERT_EQ(options.test_pose_fit, HeldOutPoseFit::kDuring);
  ASSERT_EQ(options.ba_points, TrackPointMode::kFree);
  ASSERT_EQ(options.pose_optimizer, PoseOptimizerKind::kShared);
  testing::TempDir dir;
  const std::string ckpt = dir.File("checkpoint");
  const int half = 3 * n_train + 5;  // mid-epoch, after held-out fits and importance passes

  GsTrainer a(options, &scene, CreateBackend(BackendDevice::kCpu));
  a.Initialize();
  a.TrainUntil(half);
  WriteCheckpoint(ckpt, a.MakeCheckpoint());
  a.TrainUntil(options.iterations);

  GsTrainer b(options, &scene, CreateBackend(BackendDevice::kCpu));
  b.Restore(ReadCheckpoint(ckpt));
  b.TrainUntil(options.iterations);
  GaussianParams pa, pb;
  a.backend()->ReadParameters(&pa);
  b.backend()->ReadParameters(&pb);
  EXPECT_EQ(pa.means, pb.means);
  EXPECT_EQ(pa.opacity_logits, pb.opacity_logits);
  TrackPointState ta, tb;
  a.backend()->ReadTrackPointState(&ta);
  b.backend()->ReadTrackPointState(&tb);
  EXPECT_EQ(ta.xyz, tb.xyz);
  EXPECT_EQ(ta.m, tb.m);
  EXPECT_EQ(ta.steps, tb.steps);
  // The track points moved (the BA term of training and held-out views), and the held-out poses
  // were fitted (the gauge, view 0, excepted).
  EXPECT_GT(ta.steps, 0);
  ASSERT_GT(scene.train[0].observations.size(), 10u);
  const std::vector<Eigen::Vector3d> points = a.TrackPoints();
  double moved = 0;
  for (size_t i = 0; i < points.size(); ++i) moved = std::max(moved, (points[i] - scene.points[i]).norm());
  EXPECT_GT(moved, 0.0);
  EXPECT_TRUE(a.HeldOutPose(0).ToMatrix() == PoseOf(scene.test[0].camera).ToMatrix());
  EXPECT_FALSE(a.HeldOutPose(1).ToMatrix() == PoseOf(scene.test[1].camera).ToMatrix());
  for (int k = 0; k < 2; ++k) EXPECT_TRUE(a.HeldOutPose(k).ToMatrix() == b.HeldOutPose(k).ToMatrix()) << k;
  for (int i = 0; i < n_train; ++i) EXPECT_TRUE(a.TrainingPose(i).ToMatrix() == b.TrainingPose(i).ToMatrix()) << i;
  // Importance passes ran, and their diagnostics reached the log.
  ASSERT_FALSE(a.training_log().empty());
  const ImportanceDiagnostics& d = a.training_log().back().importance;
  EXPECT_GE(d.iteration, 20);
  EXPECT_GT(d.importance_max, 0.0);
  EXPECT_GT(d.ess_birth, 0.0);
  EXPECT_LE(d.ess_birth, 1.0);
  EXPECT_EQ(b.training_log().back().importance.iteration, d.iteration);
  // The resumed run's log and counters are the whole run's.
  ASSERT_EQ(b.training_log().size(), a.training_log().size());
  for (size_t i = 0; i < a.training_log().size(); ++i) {
    EXPECT_EQ(b.training_log()[i].iteration, a.training_log()[i].iteration) << i;
    EXPECT_EQ(b.training_log()[i].loss, a.training_log()[i].loss) << i;
    EXPECT_EQ(b.training_log()[i].importance.iteration, a.training_log()[i].importance.iteration) << i;
  }
  EXPECT_EQ(b.iterations_trained(), a.iterations_trained());
}

TEST(Training, ResumeReproducesHeldOutFitTrackPointsAndScores) { ExpectResumeReproducesHeldOutFit(false); }
TEST(Training, ResumeReproducesHeldOutFitWithRefinedIntrinsics) { ExpectResumeReproducesHeldOutFit(true); }

// The backend's track-point gradient is the last TrainStep's alone (zeroed per step, as the
// parameter gradients), and the observations and track points must keep agreeing on the points.
TEST(ReprojectionLoss, TrackPointGradientIsPerStepAndPointsCoverObservations) {
  const testing::TinyScene tiny = testing::MakeTinyScene(4, 48, 32, 12, 3);
  const TrainingScene scene = testing::MakeTinyTrainingScene(tiny, /*eval=*/false);
  const TrainingView& view = scene.train[0];
  ASSERT_GT(view.observations.size(), 5u);
  std::vector<float> points;
  for (const Eigen::Vector3d& p : scene.points)
    for (int c = 0; c < 3; ++c) points.push_back(static_cast<float>(p(c)) + 0.01f * c);  // off the truth
  GaussianInitOptions init;
  init.random_count = 0;
  const GaussianParams gaussians = InitializeGaussians(scene, init);
  auto moments = [&](bool extra_step) {
    std::unique_ptr<Backend> be = CreateBackend(BackendDevice::kCpu);
    be->Initialize(gaussians, gaussians.Size());
    be->SetTrainingImages({view.camera}, {view.rgb.data()});
    be->SetTrackPoints(points);
    be->SetTrainingObservations({view.observations});
    TrainStepConfig step;
    step.reprojection_weight = 0.25f;
    step.track_point_gradients = true;
    if (extra_step) be->TrainStep(step);
    step.reprojection_weight = 0.5f;
    be->TrainStep(step);
    be->TrackPointAdamStep(TrackPointAdamConfig());
    TrackPointState state;
    be->ReadTrackPointState(&state);
    return state.m;
  };
  const std::vector<float> once = moments(false);
  EXPECT_GT(*std::max_element(once.begin(), once.end()), 0.f);
  EXPECT_EQ(moments(true), once);

  std::unique_ptr<Backend> be = CreateBackend(BackendDevice::kCpu);
  be->Initialize(gaussians, gaussians.Size());
  be->SetTrainingImages({view.camera}, {view.rgb.data()});
  be->SetTrackPoints(points);
  be->SetTrainingObservations({view.observations});
  int32_t largest = 0;
  for (const ReprojectionObservation& o : view.observations) largest = std::max(largest, o.point);
  EXPECT_THROW(be->SetTrackPoints(std::vector<float>(points.begin(), points.begin() + 3 * largest)), Error);
  std::vector<ReprojectionObservation> beyond = view.observations;
  beyond[0].point = static_cast<int32_t>(points.size() / 3);
  EXPECT_THROW(be->SetTrainingObservations({beyond}), Error);
}

TEST(Training, NonFiniteParametersStopWithTheLastGoodCheckpoint) {
  const testing::TinyScene tiny = testing::MakeTinyScene(4, 32, 24, 6, 4);
  const TrainingScene scene = testing::MakeTinyTrainingScene(tiny, false);
  GsTrainOptions options = TinyOptions(40);
  options.checkpoint_every = 10;
  options.log_every = 5;
  testing::TempDir dir;
  const std::string ckpt = dir.File("checkpoint");
  GsTrainer trainer(options, &scene, std::make_unique<PoisoningBackend>(13));
  trainer.Initialize();
  try {
    trainer.TrainUntil(40, ckpt);
    FAIL() << "divergence not detected";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("diverged"), std::string::npos) << what;
    EXPECT_NE(what.find(ckpt + " (iteration 10)"), std::string::npos) << what;
  }
  EXPECT_LE(trainer.iteration(), 20);
  const TrainingCheckpoint good = ReadCheckpoint(ckpt);
  EXPECT_EQ(good.iteration, 10);
  for (float x : good.params.means) EXPECT_TRUE(std::isfinite(x));
}

TEST(GsTrainCommand, WritesOutputsAndMetrics) {
  const testing::TinyScene tiny = testing::MakeTinyScene(9, 48, 32, 12, 5);
  testing::TempDir dir;
  testing::WriteTinyScene(tiny, dir.path());
  GsTrainOptions options = TinyOptions(60);
  options.eval = true;
  options.checkpoint_every = 30;
  options.eval_every = 30;
  const std::string out = dir.File("gs");
  const TrainingReport report =
      RunGsTrainImpl(dir.File("images"), dir.File("sparse"), out, options);
  EXPECT_EQ(report.split, "test");
  EXPECT_EQ(report.views.size(), 2u);  // view_00 and view_08
  EXPECT_TRUE(ExistsFile(JoinPaths(out, "point_cloud.ply")));
  EXPECT_TRUE(ExistsFile(JoinPaths(out, "checkpoint")));
  EXPECT_TRUE(ExistsFile(JoinPaths(out, "metrics.json")));
  const std::vector<std::string> eval_log = Split(Trim(ReadTextFile(JoinPaths(out, "eval_log.csv"))), "\n");
  ASSERT_EQ(eval_log.size(), 3u);  // the header, iterations 30 and 60
  EXPECT_EQ(eval_log[0], "iteration,num_gaussians,seconds,mean_psnr");
  EXPECT_EQ(eval_log[2].substr(0, 3), "60,");
  const Bitmap side = ReadBitmap(JoinPaths(out, "renders/view_00.png"));
  EXPECT_EQ(side.width, 96);
  EXPECT_EQ(side.height, 32);
  const GaussianParams ply = ReadGaussianPly(JoinPaths(out, "point_cloud.ply"));
  EXPECT_EQ(static_cast<int64_t>(ply.Size()), report.num_gaussians);
  const Json json = ReadJsonFile(JoinPaths(out, "metrics.json"));  // valid JSON, parsed
  EXPECT_NEAR(json["mean_psnr"].get<double>(), report.MeanPsnr(), 1e-9);
  EXPECT_EQ(json["views"][1]["name"], "view_08.png");
  EXPECT_NEAR(json["mean_psnr_pose_fit"].get<double>(), report.MeanPsnrPoseFit(), 1e-9);
  EXPECT_EQ(json["pose_refinement"]["num_views"], 7);
  EXPECT_TRUE(std::isfinite(report.MeanPsnrPoseFit()));
  EXPECT_TRUE(report.poses.enabled);
  EXPECT_GT(report.poses.max_rotation_change_deg, 0.0);  // training views moved ...

  // ... and were written back: the input model with the refined poses.
  const Reconstruction refined = ReadModel(JoinPaths(out, "sparse/0"));
  ASSERT_EQ(refined.NumImages(), tiny.reconstruction.NumImages());
  EXPECT_EQ(refined.NumPoints3D(), tiny.reconstruction.NumPoints3D());
  int moved = 0;
  for (image_t id : tiny.reconstruction.ImageIds()) {
    const Image& a = tiny.reconstruction.GetImage(id);
    const Image& b = refined.GetImage(id);
    EXPECT_EQ(a.name, b.name);
    const double angle = a.cam_from_world.rotation.angularDistance(b.cam_from_world.rotation);
    // The gauge is the first image by name, held out here: its pose never moves (nor is it fitted).
    if (a.name == "view_00.png") EXPECT_EQ(angle, 0.0);
    moved += angle > 1e-7;
  }
  EXPECT_GE(moved, 5);
  if (!testing::RealColmapExecutable().empty()) {
    const std::string log = dir.File("analyzer.log");
    SubprocessOptions so;
    so.log_path = log;
    const SubprocessResult r =
        RunSubprocess({testing::RealColmapExecutable(), "model_analyzer", "--path", JoinPaths(out, "sparse/0")}, so);
    EXPECT_EQ(r.exit_code, 0) << r.Tail();
    EXPECT_NE(ReadTextFile(log).find("Registered images: 9"), std::string::npos) << ReadTextFile(log);
  }

  // Resume to more iterations continues from the checkpoint.
  options.iterations = 90;
  options.resume = true;
  const TrainingReport resumed = RunGsTrainImpl(dir.File("images"), dir.File("sparse"), out, options);
  EXPECT_EQ(resumed.iterations, 90);
  // The logs are the whole run's, not only what followed the resume.
  const std::vector<std::string> resumed_eval = Split(Trim(ReadTextFile(JoinPaths(out, "eval_log.csv"))), "\n");
  ASSERT_EQ(resumed_eval.size(), 4u);  // the header, iterations 30, 60 and 90
  EXPECT_EQ(resumed_eval[1].substr(0, 3), "30,");
  EXPECT_EQ(resumed_eval[3].substr(0, 3), "90,");
  EXPECT_GT(resumed.train_seconds, report.train_seconds);
}

// Starts `colmap gs_train ARGS` in the background (output to `log`); returns its pid.
pid_t SpawnFrontEnd(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> storage = {testing::FrontEndExecutable(), "gs_train"};
  storage.insert(storage.end(), args.begin(), args.end());
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv;
    for (std::string& a : storage) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

std::map<std::string, std::string> FolderContents(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[e.path().string()] = ReadTextFile(e.path().string());
  return out;
}

// A finished output folder survives a new run into it that is interrupted (SIGINT mid-training)
// or fails on its input, byte for byte; the interrupted run resumes from its own checkpoint;
// a checkpoint of other data is refused.
TEST(GsTrainCommand, FinishedOutputsSurviveInterruptedAndFailedRuns) {
  const testing::TinyScene tiny = testing::MakeTinyScene(6, 48, 32, 12, 8);
  testing::TempDir dir;
  testing::WriteTinyScene(tiny, dir.path());
  const std::string out = dir.File("gs");
  const std::vector<std::string> common = {"--image_path", dir.File("images"), "--input_path", dir.File("sparse"),
                                           "--output_path", out, "--GsTrain.device", "cpu", "--GsTrain.cap_max",
                                           "2000", "--GsTrain.refine_start", "10", "--GsTrain.refine_every", "10"};
  auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = common;
    args.insert(args.end(), extra.begin(), extra.end());
    int status = 0;
    waitpid(SpawnFrontEnd(args, dir.File("run.log")), &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  };
  ASSERT_EQ(run({"--GsTrain.iterations", "40"}), 0) << ReadTextFile(dir.File("run.log"));
  const auto finished = FolderContents(out);
  ASSERT_TRUE(finished.count(JoinPaths(out, "metrics.json")));
  ASSERT_TRUE(finished.count(JoinPaths(out, "gs_train.ini")));
  EXPECT_FALSE(ExistsDir(GsTrainWorkPath(out)));

  // A new, longer run into the same folder, interrupted once it has written a checkpoint.
  std::vector<std::string> args = common;
  args.insert(args.end(), {"--GsTrain.iterations", "200000", "--GsTrain.checkpoint_every", "20"});
  const pid_t pid = SpawnFrontEnd(args, dir.File("interrupted.log"));
  const std::string partial_checkpoint = JoinPaths(GsTrainWorkPath(out), "checkpoint");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (!ExistsFile(partial_checkpoint) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(ExistsFile(partial_checkpoint)) << ReadTextFile(dir.File("interrupted.log"));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) || WEXITSTATUS(status) != 0);
  EXPECT_EQ(FolderContents(out), finished) << "the finished run's outputs changed";

  // A run that fails on its input writes nothing, not even its settings.
  std::rename(dir.File("images/view_03.png").c_str(), dir.File("view_03.png").c_str());
  EXPECT_EQ(run({"--GsTrain.iterations", "40", "--GsTrain.sh_degree", "1"}), 1);
  std::rename(dir.File("view_03.png").c_str(), dir.File("images/view_03.png").c_str());
  EXPECT_EQ(FolderContents(out), finished);
  EXPECT_TRUE(ExistsFile(partial_checkpoint));  // nor touches the interrupted run

  // A checkpoint of other data (another downscale: other image sizes) is refused, naming it.
  EXPECT_EQ(run({"--GsTrain.iterations", "100", "--GsTrain.resume", "1", "--GsTrain.downscale", "2"}), 1);
  EXPECT_NE(ReadTextFile(dir.File("run.log")).find("another model, split or image size"), std::string::npos)
      << ReadTextFile(dir.File("run.log"));
  EXPECT_EQ(FolderContents(out), finished);

  // Resuming finishes the interrupted run and only then replaces the folder.
  ASSERT_EQ(run({"--GsTrain.iterations", "100", "--GsTrain.resume", "1", "--GsTrain.checkpoint_every", "20"}), 0)
      << ReadTextFile(dir.File("run.log"));
  EXPECT_NE(ReadTextFile(dir.File("run.log")).find("Resuming from " + partial_checkpoint), std::string::npos);
  EXPECT_FALSE(ExistsDir(GsTrainWorkPath(out)));
  EXPECT_EQ(ReadJsonFile(JoinPaths(out, "metrics.json"))["iterations"], 100);
}

TEST(GsTrainCommand, RejectsBadInput) {
  const testing::TinyScene tiny = testing::MakeTinyScene(4, 32, 24, 6, 6);
  const GsTrainOptions options = TinyOptions(5);
  auto expect_error = [&](const std::string& dir, const std::string& needle) {
    try {
      RunGsTrainImpl(JoinPaths(dir, "images"), JoinPaths(dir, "sparse"), JoinPaths(dir, "gs"), options);
      ADD_FAILURE() << "no error, expected one mentioning '" << needle << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  {  // missing image
    testing::TempDir dir;
    testing::WriteTinyScene(tiny, dir.path());
    std::remove(JoinPaths(dir.path(), "images/view_02.png").c_str());
    expect_error(dir.path(), "view_02.png");
  }
  {  // image size does not match the camera
    testing::TempDir dir;
    testing::TinyScene other = tiny;
    other.reconstruction.GetCamera(1).width = 40;
    testing::WriteTinyScene(tiny, dir.path());
    WriteModel(JoinPaths(dir.path(), "sparse"), other.reconstruction, ModelFormat::kText);
    expect_error(dir.path(), "32x24");
  }
  {  // distorted camera
    testing::TempDir dir;
    testing::TinyScene other = tiny;
    Camera& cam = other.reconstruction.GetCamera(1);
    cam.model_id = CameraModelId::kSimpleRadial;
    cam.params = {cam.params[0], cam.params[2], cam.params[3], 0.01};
    testing::WriteTinyScene(other, dir.path());
    expect_error(dir.path(), "image_undistorter");
  }
  {  // no model
    testing::TempDir dir;
    expect_error(dir.path(), "sparse");
  }
}

TEST(GsTrainCommand, EmptyPointCloudFallsBackToRandomInit) {
  testing::TinyScene tiny = testing::MakeTinyScene(4, 32, 24, 6, 7);
  for (point3D_t id : std::vector<point3D_t>(tiny.reconstruction.Point3DIds())) tiny.reconstruction.DeletePoint3D(id);
  testing::TempDir dir;
  testing::WriteTinyScene(tiny, dir.path());
  GsTrainOptions options = TinyOptions(10);
  options.random_init_count = 500;
  options.iterations = 1;
  options.random_init_visible_fraction = 1.0;  // 4 views on a ring: all must see a point
  const TrainingReport r = RunGsTrainImpl(dir.File("images"), dir.File("sparse"), dir.File("gs"), options);
  EXPECT_EQ(r.num_gaussians, 500);
  // The random cloud fills the region the ring of cameras looks at (around the
  // origin), not the whole cube of +-3 extents (about +-10 here).
  const GaussianParams p = ReadGaussianPly(dir.File("gs/point_cloud.ply"));
  int inside = 0;
  for (size_t i = 0; i < p.Size(); ++i)
    inside += Eigen::Vector3d(p.means[i * 3], p.means[i * 3 + 1], p.means[i * 3 + 2]).norm() < 3.0;
  EXPECT_GT(inside, 450) << inside;
  // Vanilla MCMC's plain cube: most points land outside.
  options.random_init_visible_fraction = 0.0;
  RunGsTrainImpl(dir.File("images"), dir.File("sparse"), dir.File("gs_cube"), options);
  const GaussianParams q = ReadGaussianPly(dir.File("gs_cube/point_cloud.ply"));
  int inside_cube = 0;
  for (size_t i = 0; i < q.Size(); ++i)
    inside_cube += Eigen::Vector3d(q.means[i * 3], q.means[i * 3 + 1], q.means[i * 3 + 2]).norm() < 3.0;
  EXPECT_LT(inside_cube, 100) << inside_cube;
}

}  // namespace
}  // namespace salientgs
