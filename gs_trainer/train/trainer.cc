#include "gs_trainer/train/trainer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>
#include <type_traits>

#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/timer.h"
#include "gs_trainer/optim/lr_schedule.h"
#include "gs_trainer/scene/gaussian_init.h"
#include "gs_trainer/train/importance_guidance.h"

namespace salientgs {
namespace {

McmcOptions MakeMcmcOptions(const GsTrainOptions& o) {
  McmcOptions m;
  m.cap_max = o.cap_max;
  m.refine_start = o.refine_start;
  m.refine_stop = o.refine_stop;
  m.refine_every = o.refine_every;
  m.min_opacity = o.min_opacity;
  m.growth_rate = o.growth_rate;
  return m;
}

std::unique_ptr<GaussianSampler> DefaultSampler(std::unique_ptr<GaussianSampler> s, const GsTrainOptions& options,
                                                const TrainingScene* scene, const std::vector<RenderCamera>* cameras) {
  if (s) return s;
  if (options.importance_guidance) return MakeGuidedSampler(options, scene, cameras);
  return std::make_unique<OpacitySampler>();
}

uint8_t ToByte(float v) { return static_cast<uint8_t>(std::lround(std::min(1.f, std::max(0.f, v)) * 255.f)); }

}  // namespace

GsTrainer::GsTrainer(const GsTrainOptions& options, const TrainingScene* scene, std::unique_ptr<Backend> backend,
                     std::unique_ptr<GaussianSampler> sampler)
    : options_(options),
      scene_(scene),
      backend_(std::move(backend)),
      cameras_(CamerasOf(scene)),
      strategy_(MakeMcmcOptions(options), DefaultSampler(std::move(sampler), options, scene, &cameras_)),
      rng_(static_cast<uint64_t>(options.seed)) {
  if (!options_.Check()) THROW_ERROR("invalid --GsTrain options (see the log above)");
  THROW_CHECK(scene_ != nullptr && backend_ != nullptr);
  for (const TrainingView& v : scene_->test) held_out_poses_.push_back(PoseOf(v.camera));
  // The gauge: the first image by name is held out when held-out views exist (every
  // test_every-th image from the first), so then no training view is fixed.
  const bool gauge_held_out = options_.pose_gauge == PoseGauge::kFirstImage && !scene_->test.empty();
  if (options_.pose_opt) {
    std::vector<Rigid3d> initial;
    for (const TrainingView& v : scene_->train) initial.push_back(PoseOf(v.camera));
    PoseRefinerOptions po;
    po.rotation_lr = options_.pose_lr;
    po.translation_lr = options_.pose_lr * scene_->extent;
    po.fixed_view = gauge_held_out ? -1 : 0;
    po.shared = options_.pose_optimizer == PoseOptimizerKind::kShared;
    poses_ = std::make_unique<PoseRefiner>(std::move(initial), po);
    if (options_.test_pose_fit == HeldOutPoseFit::kDuring && !scene_->test.empty()) {
      PoseRefinerOptions ho = po;
      ho.rotation_lr = options_.test_pose_lr;
      ho.translation_lr = options_.test_pose_lr * scene_->extent;
      ho.fixed_view = gauge_held_out ? 0 : -1;
      held_out_fit_ = std::make_unique<PoseRefiner>(held_out_poses_, ho);
    }
  }
  if (options_.intrinsics_opt) {
    std::vector<int> camera_of_view;
    std::vector<PinholeIntrinsics> initial;
    for (const TrainingView& v : scene_->train) {
      auto it = camera_index_.find(v.camera_id);
      if (it == camera_index_.end()) {
        it = camera_index_.emplace(v.camera_id, static_cast<int>(initial.size())).first;
        initial.push_back(IntrinsicsOf(v.camera));
      }
      camera_of_view.push_back(it->second);
    }
    IntrinsicsRefinerOptions io;
    io.focal_lr = options_.focal_lr;
    io.principal_point_lr = options_.principal_point_lr;
    intrinsics_ = std::make_unique<IntrinsicsRefiner>(std::move(camera_of_view), std::move(initial), io);
  }
}

PinholeIntrinsics GsTrainer::CameraIntrinsics(camera_t camera_id, const PinholeIntrinsics& fallback) const {
  const auto it = camera_index_.find(camera_id);
  if (!intrinsics_ || it == camera_index_.end()) return fallback;
  return intrinsics_->Intrinsics(it->second);
}

RenderCamera GsTrainer::InputPoseCamera(const TrainingView& view) const {
  return WithIntrinsics(view.camera, CameraIntrinsics(view.camera_id, IntrinsicsOf(view.camera)));
}

RenderCamera GsTrainer::HeldOutCamera(int view) const {
  THROW_CHECK_MSG(view >= 0 && view < static_cast<int>(held_out_poses_.size()), "held-out view " << view);
  return WithPose(InputPoseCamera(scene_->test[view]), held_out_poses_[view]);
}

void GsTrainer::ApplyIntrinsics(int camera_index) {
  const PinholeIntrinsics k = intrinsics_->Intrinsics(camera_index);
  for (int v = 0; v < intrinsics_->NumViews(); ++v) {
    if (intrinsics_->CameraOfView(v) != camera_index) continue;
    cameras_[v] = WithIntrinsics(cameras_[v], k);
    backend_->SetTrainingCamera(v, cameras_[v]);
  }
}

std::vector<RenderCamera> GsTrainer::CamerasOf(const TrainingScene* scene) {
  THROW_CHECK(scene != nullptr);
  std::vector<RenderCamera> cameras;
  for (const TrainingView& v : scene->train) cameras.push_back(v.camera);
  return cameras;
}

void GsTrainer::UploadViews() {
  std::vector<RenderCamera> cameras = cameras_;
  std::vector<const float*> images;
  std::vector<std::vector<ReprojectionObservation>> observations;
  for (const TrainingView& v : scene_->train) {
    images.push_back(v.rgb.data());
    observations.push_back(v.observations);
  }
  for (size_t k = 0; k < scene_->test.size(); ++k) {
    cameras.push_back(HeldOutCamera(static_cast<int>(k)));
    images.push_back(scene_->test[k].rgb.data());
    observations.push_back(scene_->test[k].observations);  // the BA term of the fit during training
  }
  backend_->SetTrainingImages(cameras, images);
  std::vector<float> points;
  points.reserve(scene_->points.size() * 3);
  for (const Eigen::Vector3d& p : scene_->points)
    for (int c = 0; c < 3; ++c) points.push_back(static_cast<float>(p(c)));
  backend_->SetTrackPoints(points);
  backend_->SetTrainingObservations(observations);
}

// The pose schedule's factor: pose_lr decaying log-linearly to pose_lr_final, over pose_lr.
static double PoseScheduleFactor(const GsTrainOptions& o, int iteration) {
  return ExponentialDecayLr(o.pose_lr, std::max(o.pose_lr_final, 1e-30), iteration, o.iterations) / o.pose_lr;
}

double GsTrainer::PoseLrScale(int iteration) const {
  if (!poses_ || iteration < options_.pose_opt_start || options_.pose_lr <= 0) return 0;
  return PoseScheduleFactor(options_, iteration);
}

double GsTrainer::IntrinsicsLrScale(int iteration) const {
  if (!intrinsics_ || iteration < options_.pose_opt_start) return 0;
  if (options_.pose_lr > 0) return PoseScheduleFactor(options_, iteration);
  return ExponentialDecayLr(1.0, 0.01, iteration, options_.iterations);
}

Rigid3d GsTrainer::TrainingPose(int view) const {
  THROW_CHECK_MSG(view >= 0 && view < static_cast<int>(cameras_.size()), "training view " << view);
  return poses_ ? poses_->Pose(view) : PoseOf(cameras_[view]);
}

Rigid3d GsTrainer::HeldOutPose(int view) const {
  THROW_CHECK_MSG(view >= 0 && view < static_cast<int>(held_out_poses_.size()), "held-out view " << view);
  return held_out_poses_[view];
}

std::vector<Eigen::Vector3d> GsTrainer::TrackPoints() const {
  TrackPointState state;
  backend_->ReadTrackPointState(&state);
  THROW_CHECK_EQ(state.xyz.size(), scene_->points.size() * 3);
  std::vector<Eigen::Vector3d> out(scene_->points.size());
  for (size_t i = 0; i < out.size(); ++i) {
    // An untouched point keeps its exact double value (no float round trip).
    const Eigen::Vector3f p(state.xyz[3 * i], state.xyz[3 * i + 1], state.xyz[3 * i + 2]);
    out[i] = p == scene_->points[i].cast<float>() ? scene_->points[i] : p.cast<double>();
  }
  return out;
}

double GsTrainer::TrackPointLr(int iteration) const {
  return options_.ba_points_lr * scene_->extent *
         ExponentialDecayLr(1.0, 0.01, iteration, options_.iterations);
}

void GsTrainer::SetReprojectionTerm(int iteration, TrainStepConfig* step) const {
  const bool cameras_refined = PoseLrScale(iteration) > 0 || IntrinsicsLrScale(iteration) > 0;
  step->reprojection_weight = cameras_refined && options_.ba_loss ? static_cast<float>(options_.ba_lambda) : 0.f;
  step->reprojection_loss = options_.ba_robust;
  step->huber_delta = static_cast<float>(options_.ba_huber_delta);
  step->track_point_gradients = step->reprojection_weight > 0 && options_.ba_points == TrackPointMode::kFree;
}

void GsTrainer::ApplyPoses(const std::vector<int>& views) {
  for (int v : views) {
    cameras_[v] = WithPose(cameras_[v], poses_->Pose(v));
    backend_->SetTrainingCamera(v, cameras_[v]);
  }
}

void GsTrainer::HeldOutPoseSteps(int iteration) {
  const int n_train = static_cast<int>(scene_->train.size()), n_test = static_cast<int>(scene_->test.size());
  // The released reference decays the fit's lr 100x over all its updates: one per held-out view and epoch.
  const int epochs = (options_.iterations + n_train - 1) / n_train;
  TrainStepConfig step;
  step.sh_degree = std::min(iteration / options_.sh_degree_interval, options_.sh_degree);
  step.background = options_.BackgroundColor();
  step.ssim_lambda = static_cast<float>(options_.ssim_lambda);
  step.opacity_reg = step.scale_reg = 0.f;  // only the camera (and track point) gradients are used
  SetReprojectionTerm(iteration, &step);
  // Passes before this one: one per epoch end since the first with pose refinement on (the
  // reference's scheduler counts only the updates it made).
  const int first_pass_epoch = (std::max(options_.pose_opt_start, 1) + n_train - 1) / n_train;
  const int pass = std::max(0, (iteration + n_train - 1) / n_train - first_pass_epoch);
  // The intrinsics may have moved since the last pass (ApplyIntrinsics updates training views only).
  for (int k = 0; k < n_test; ++k) backend_->SetTrainingCamera(n_train + k, HeldOutCamera(k));
  for (int k = 0; k < n_test; ++k) {
    step.image_index = n_train + k;
    backend_->TrainStep(step);
    const int updates = pass * n_test + k;
    const double lr_scale = ExponentialDecayLr(1.0, 0.01, updates, std::max(1, epochs * n_test));
    for (int v : held_out_fit_->Step(k, backend_->ReadViewMatrixGradient(), lr_scale)) {
      held_out_poses_[v] = held_out_fit_->Pose(v);
      backend_->SetTrainingCamera(n_train + v, HeldOutCamera(v));
    }
    if (step.track_point_gradients) {
      TrackPointAdamConfig adam;
      adam.lr = static_cast<float>(TrackPointLr(iteration));
      backend_->TrackPointAdamStep(adam);
    }
  }
}

void GsTrainer::Initialize() {
  GaussianInitOptions init;
  init.sh_degree = options_.sh_degree;
  init.init_opacity = options_.init_opacity;
  init.init_scale = options_.init_scale;
  init.max_count = options_.cap_max;
  init.random_count = options_.random_init_count;
  init.random_extent = options_.random_init_extent;
  init.random_visible_fraction = options_.random_init_visible_fraction;
  init.seed = static_cast<uint64_t>(options_.seed);
  const GaussianParams params = InitializeGaussians(*scene_, init);
  backend_->Initialize(params, options_.cap_max);
  UploadViews();
  iteration_ = 0;
  order_.clear();
  order_position_ = 0;
  LOG(INFO) << "Initialised " << params.Size() << " Gaussians on " << backend_->Name();
}

namespace {

template <typename Row>
CheckpointRecords PackRecords(const std::vector<Row>& rows) {
  static_assert(std::is_trivially_copyable<Row>::value, "log rows are checkpointed as bytes");
  CheckpointRecords records;
  records.record_size = sizeof(Row);
  records.bytes.resize(rows.size() * sizeof(Row));
  if (!rows.empty()) std::memcpy(records.bytes.data(), rows.data(), records.bytes.size());
  return records;
}

// Rows of another layout (a checkpoint of another build) are dropped with a warning: the log
// then starts at the resume.
template <typename Row>
std::vector<Row> UnpackRecords(const CheckpointRecords& records, const char* what) {
  std::vector<Row> rows;
  if (records.bytes.empty()) return rows;
  if (records.record_size != sizeof(Row) || records.bytes.size() % sizeof(Row) != 0) {
    LOG(WARNING) << "The checkpoint's " << what << " was written by another build; the log starts at the resume";
    return rows;
  }
  rows.resize(records.bytes.size() / sizeof(Row));
  std::memcpy(rows.data(), records.bytes.data(), records.bytes.size());
  return rows;
}

}  // namespace

void GsTrainer::Restore(const TrainingCheckpoint& c) {
  if (!c.scene_fingerprint.empty() && c.scene_fingerprint != SceneFingerprint(*scene_)) {
    THROW_ERROR("the checkpoint was written for another model, split or image size (other --input_path, "
                "--GsTrain.downscale or --GsTrain.eval?)");
  }
  THROW_CHECK_MSG(c.num_train_views == static_cast<int>(scene_->train.size()),
                  "the checkpoint was written for " << c.num_train_views << " training views, this scene has "
                                                    << scene_->train.size() << " (other data or --GsTrain.eval?)");
  THROW_CHECK_MSG(c.params.sh_degree == options_.sh_degree,
                  "the checkpoint has SH degree " << c.params.sh_degree << ", --GsTrain.sh_degree is "
                                                  << options_.sh_degree);
  THROW_CHECK_MSG(c.iteration <= options_.iterations, "the checkpoint is at iteration "
                                                          << c.iteration << ", beyond --GsTrain.iterations "
                                                          << options_.iterations);
  backend_->Initialize(c.params, std::max<int64_t>(options_.cap_max, c.params.Size()));
  backend_->WriteOptimizerState(c.optimizer);
  if (poses_) {
    if (c.pose_state.empty()) {
      LOG(WARNING) << "The checkpoint has no pose state (written with --GsTrain.pose_opt 0); poses restart "
                      "from the input model";
    } else {
      poses_->RestoreState(c.pose_state);
      // Only moved views: a float -> double -> float round trip of an untouched pose could flip last bits.
      for (int i = 0; i < poses_->NumViews(); ++i)
        if (poses_->Moved(i)) cameras_[i] = WithPose(cameras_[i], poses_->Pose(i));
    }
  }
  if (intrinsics_) {
    if (c.intrinsics_state.empty()) {
      LOG(WARNING) << "The checkpoint has no intrinsics state (written with --GsTrain.intrinsics_opt 0); "
                      "intrinsics restart from the input model";
    } else {
      intrinsics_->RestoreState(c.intrinsics_state);
      for (int v = 0; v < intrinsics_->NumViews(); ++v)
        cameras_[v] = WithIntrinsics(cameras_[v], intrinsics_->Intrinsics(intrinsics_->CameraOfView(v)));
    }
  }
  if (held_out_fit_ && !c.held_out_pose_state.empty()) {
    held_out_fit_->RestoreState(c.held_out_pose_state);
    for (int k = 0; k < held_out_fit_->NumViews(); ++k) held_out_poses_[k] = held_out_fit_->Pose(k);
  }
  UploadViews();
  if (!c.track_points.xyz.empty()) backend_->WriteTrackPointState(c.track_points);
  strategy_.sampler()->RestoreState(c.sampler_state);
  std::istringstream rs(c.rng_state);
  rs >> rng_;
  THROW_CHECK_MSG(!rs.fail(), "the checkpoint's random state is corrupt");
  order_ = c.image_order;
  order_position_ = c.order_position;
  train_seconds_ = c.train_seconds;
  iterations_trained_ = static_cast<int>(c.iterations_trained);
  training_log_ = UnpackRecords<TrainingLogRow>(c.training_log, "training log");
  eval_log_ = UnpackRecords<HeldOutEvalRow>(c.eval_log, "held-out log");
  iteration_ = c.iteration;
  last_good_checkpoint_ = c.iteration;
  LOG(INFO) << "Resumed at iteration " << c.iteration << " with " << c.params.Size() << " Gaussians";
}


TrainingCheckpoint GsTrainer::MakeCheckpoint() const { return MakeCheckpointWith(train_seconds_, iterations_trained_); }

TrainingCheckpoint GsTrainer::MakeCheckpointWith(double train_seconds, int iterations_trained) const {
  TrainingCheckpoint c;
  c.train_seconds = train_seconds;
  c.iterations_trained = iterations_trained;
  c.training_log = PackRecords(training_log_);
  c.eval_log = PackRecords(eval_log_);
  c.iteration = iteration_;
  c.num_train_views = static_cast<int>(scene_->train.size());
  c.scene_fingerprint = SceneFingerprint(*scene_);
  backend_->ReadParameters(&c.params);
  backend_->ReadOptimizerState(&c.optimizer);
  std::ostringstream rs;
  rs << rng_;
  c.rng_state = rs.str();
  c.image_order = order_;
  c.order_position = order_position_;
  if (poses_) c.pose_state = poses_->State();
  if (intrinsics_) c.intrinsics_state = intrinsics_->State();
  if (held_out_fit_) c.held_out_pose_state = held_out_fit_->State();
  backend_->ReadTrackPointState(&c.track_points);
  c.sampler_state = strategy_.sampler()->State();
  return c;
}

double GsTrainer::MeansLr(int iteration) const {
  return scene_->extent * ExponentialDecayLr(options_.means_lr, options_.means_lr_final, iteration,
                                             options_.iterations);
}

int GsTrainer::NextImage() {
  // A fresh random permutation per epoch (3DGS: without replacement).
  if (order_position_ >= static_cast<int>(order_.size())) {
    order_.resize(scene_->train.size());
    std::iota(order_.begin(), order_.end(), 0);
    std::shuffle(order_.begin(), order_.end(), rng_);
    order_position_ = 0;
  }
  return order_[order_position_++];
}

void GsTrainer::GuardFinite(double loss) const {
  const int64_t bad = backend_->CountNonFinite();
  if (bad == 0 && std::isfinite(loss)) return;
  std::ostringstream what;
  if (bad > 0) {
    what << bad << " non-finite Gaussian parameters";
  } else {
    what << "the loss is " << loss;
  }
  std::ostringstream where;
  if (last_good_checkpoint_ >= 0 && !last_good_checkpoint_path_.empty()) {
    where << "the last good checkpoint is " << last_good_checkpoint_path_ << " (iteration " << last_good_checkpoint_
          << ")";
  } else {
    where << "no checkpoint was written before";
  }
  THROW_ERROR("Training diverged: " << what.str() << " at iteration " << iteration_
                                    << "; no output was written, " << where.str()
                                    << ". Try lower learning rates, or resume with --GsTrain.resume 1.");
}

void GsTrainer::WriteGoodCheckpoint(const std::string& path, double train_seconds, int iterations_trained) {
  GuardFinite(backend_->LastStepStats().loss);
  WriteCheckpoint(path, MakeCheckpointWith(train_seconds, iterations_trained));
  last_good_checkpoint_ = iteration_;
  last_good_checkpoint_path_ = path;
}

void GsTrainer::TrainUntil(int until, const std::string& checkpoint_path) {
  until = std::min(until, options_.iterations);
  if (!checkpoint_path.empty() && last_good_checkpoint_ >= 0 && last_good_checkpoint_path_.empty())
    last_good_checkpoint_path_ = checkpoint_path;  // the one we resumed from
  const std::array<float, 3> bg = options_.BackgroundColor();
  ProgressBar progress("training", until);
  progress.Update(iteration_);
  Timer timer;
  double checkpoint_seconds = 0;  // checkpoint writes and held-out evaluations: not training time
  const int start = iteration_;
  while (iteration_ < until) {
    const int it = iteration_;
    TrainStepConfig step;
    step.image_index = NextImage();
    step.sh_degree = std::min(it / options_.sh_degree_interval, options_.sh_degree);
    step.background = bg;
    step.ssim_lambda = static_cast<float>(options_.ssim_lambda);
    step.opacity_reg = static_cast<float>(options_.opacity_reg);
    step.scale_reg = static_cast<float>(options_.scale_reg);
    const double pose_lr_scale = PoseLrScale(it), intrinsics_lr_scale = IntrinsicsLrScale(it);
    SetReprojectionTerm(it, &step);
    backend_->TrainStep(step);
    if (pose_lr_scale > 0 || intrinsics_lr_scale > 0) {
      const CameraGradient g = backend_->ReadCameraGradient();
      const int view = step.image_index;
      if (pose_lr_scale > 0) ApplyPoses(poses_->Step(view, g.viewmat, pose_lr_scale));
      if (intrinsics_lr_scale > 0 && intrinsics_->Step(view, g.intrinsics, intrinsics_lr_scale))
        ApplyIntrinsics(intrinsics_->CameraOfView(view));
    }
    if (step.track_point_gradients) {
      TrackPointAdamConfig track_adam;
      track_adam.lr = static_cast<float>(TrackPointLr(it));
      backend_->TrackPointAdamStep(track_adam);
    }

    AdamConfig adam;
    adam.lr[static_cast<int>(ParamGroup::kMeans)] = static_cast<float>(MeansLr(it));
    adam.lr[static_cast<int>(ParamGroup::kShDc)] = static_cast<float>(options_.sh_dc_lr);
    adam.lr[static_cast<int>(ParamGroup::kShRest)] = static_cast<float>(options_.sh_rest_lr);
    adam.lr[static_cast<int>(ParamGroup::kOpacity)] = static_cast<float>(options_.opacity_lr);
    adam.lr[static_cast<int>(ParamGroup::kLogScales)] = static_cast<float>(options_.scales_lr);
    adam.lr[static_cast<int>(ParamGroup::kQuats)] = static_cast<float>(options_.quats_lr);
    adam.eps = static_cast<float>(options_.adam_eps);
    backend_->AdamStep(adam);

    // gsplat order: the strategy runs after the optimiser step.
    if (strategy_.IsRefineIteration(it)) strategy_.Refine(it, backend_.get(), &rng_);

    NoiseConfig noise;
    noise.scale = static_cast<float>(options_.noise_lr * MeansLr(it + 1));  // lr after the scheduler step
    noise.seed = static_cast<uint64_t>(options_.seed);
    noise.counter = static_cast<uint64_t>(it);
    backend_->AddPositionNoise(noise);
    iteration_ = it + 1;

    if (iteration_ % options_.log_every == 0 || iteration_ == until) {
      const StepStats stats = backend_->LastStepStats();
      GuardFinite(stats.loss);
      std::ostringstream status;
      status.precision(4);
      status << "loss " << stats.loss << " (L1 " << stats.l1 << ", SSIM " << stats.ssim;
      if (stats.reprojection_error > 0) status << ", reproj " << stats.reprojection_error << " px";
      status << "), " << backend_->Count() << " Gaussians";
      progress.Update(iteration_, status.str());
      TrainingLogRow row;
      row.iteration = iteration_;
      row.loss = stats.loss;
      row.l1 = stats.l1;
      row.ssim = stats.ssim;
      row.num_gaussians = static_cast<int64_t>(backend_->Count());
      row.seconds = train_seconds_ + timer.ElapsedSeconds() - checkpoint_seconds;
      row.reprojection_error = stats.reprojection_error;
      if (const ImportanceDiagnostics* d = strategy_.sampler()->Diagnostics()) row.importance = *d;
      // Resumed before this run's first pass: the latest pass is the one logged before.
      if (row.importance.iteration < 0 && !training_log_.empty()) row.importance = training_log_.back().importance;
      training_log_.push_back(row);
    }
    if (options_.eval_every > 0 && !scene_->test.empty() &&
        (iteration_ % options_.eval_every == 0 || iteration_ == options_.iterations)) {
      Timer eval_timer;
      HeldOutEvalRow row;
      row.iteration = iteration_;
      row.num_gaussians = static_cast<int64_t>(backend_->Count());
      row.seconds = train_seconds_ + timer.ElapsedSeconds() - checkpoint_seconds;
      row.mean_psnr = HeldOutPsnrNow();
      eval_log_.push_back(row);
      checkpoint_seconds += eval_timer.ElapsedSeconds();
    }
    // After every epoch (and the last, partial one), as the released reference.
    const int n_train = static_cast<int>(scene_->train.size());
    // Gated as the reference's pose_opt_active(step) with step = the iterations done.
    if (held_out_fit_ && PoseLrScale(iteration_) > 0 &&
        (iteration_ % n_train == 0 || iteration_ == options_.iterations))
      HeldOutPoseSteps(iteration_);
    if (!checkpoint_path.empty() && options_.checkpoint_every > 0 && iteration_ % options_.checkpoint_every == 0 &&
        iteration_ < options_.iterations) {
      Timer write_timer;
      WriteGoodCheckpoint(checkpoint_path, train_seconds_ + timer.ElapsedSeconds() - checkpoint_seconds,
                          iterations_trained_ + iteration_ - start);
      checkpoint_seconds += write_timer.ElapsedSeconds();  // not training time
    }
  }
  const double seconds = timer.ElapsedSeconds() - checkpoint_seconds;
  train_seconds_ += seconds;
  iterations_trained_ += iteration_ - start;
  std::ostringstream done;
  done << backend_->Count() << " Gaussians";
  progress.Finish(done.str());
  if (iteration_ > start) {
    LOG(INFO) << "Trained iterations " << start << ".." << iteration_ << " in " << seconds << " s ("
              << (iteration_ - start) / std::max(1e-9, seconds) << " it/s; checkpoints took " << checkpoint_seconds
              << " s more)";
  }
  if (!checkpoint_path.empty() && iteration_ == options_.iterations)
    WriteGoodCheckpoint(checkpoint_path, train_seconds_, iterations_trained_);
}

double GsTrainer::HeldOutPsnrNow() const {
  const std::array<float, 3> bg = options_.BackgroundColor();
  const int sh_degree = std::min(iteration_ / options_.sh_degree_interval, options_.sh_degree);
  double sum = 0;
  for (size_t k = 0; k < scene_->test.size(); ++k) {
    RenderOutput r;
    backend_->Render(HeldOutCamera(static_cast<int>(k)), sh_degree, bg, &r);
    sum += ComputePsnr(r.rgb, scene_->test[k].rgb);
  }
  return sum / std::max<size_t>(1, scene_->test.size());
}

std::vector<ViewMetrics> GsTrainer::Evaluate(const std::vector<TrainingView>& views, const std::string& render_dir) {
  const std::array<float, 3> bg = options_.BackgroundColor();
  std::vector<ViewMetrics> out;
  const bool live = &views == &scene_->train, held_out = &views == &scene_->test;
  for (size_t i = 0; i < views.size(); ++i) {
    const TrainingView& v = views[i];
    RenderOutput r;
    backend_->Render(live ? cameras_[i] : held_out ? InputPoseCamera(v) : v.camera, options_.sh_degree, bg, &r);
    ViewMetrics m;
    m.name = v.name;
    m.psnr = ComputePsnr(r.rgb, v.rgb);
    m.ssim = ComputeSsim(r.rgb, v.rgb, r.width, r.height);
    out.push_back(m);
    if (!render_dir.empty()) {
      Bitmap side;
      side.width = 2 * r.width;
      side.height = r.height;
      side.channels = 3;
      side.data.resize(static_cast<size_t>(side.width) * side.height * 3);
      for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x)
          for (int c = 0; c < 3; ++c) {
            const size_t i = (static_cast<size_t>(y) * r.width + x) * 3 + c;
            side.At(x, y, c) = ToByte(r.rgb[i]);
            side.At(x + r.width, y, c) = ToByte(v.rgb[i]);
          }
      WriteBitmap(JoinPaths(render_dir, RenderFileName(v.name)), side);
    }
  }
  return out;
}

std::vector<ViewMetrics> GsTrainer::EvaluateHeldOut(const std::string& render_dir) {
  const std::vector<TrainingView>& test = scene_->test;
  if (held_out_fit_) {
    // Fitted during training: metrics at the SfM poses and at the fitted ones.
    std::vector<ViewMetrics> out = Evaluate(test, "");
    std::vector<TrainingView> fitted_views;
    for (size_t k = 0; k < test.size(); ++k) {
      TrainingView fitted;
      fitted.name = test[k].name;
      fitted.camera = HeldOutCamera(static_cast<int>(k));
      fitted.rgb = test[k].rgb;
      fitted_views.push_back(std::move(fitted));
    }
    const std::vector<ViewMetrics> after = Evaluate(fitted_views, render_dir);
    for (size_t k = 0; k < out.size(); ++k) {
      out[k].psnr_pose_fit = after[k].psnr;
      out[k].ssim_pose_fit = after[k].ssim;
      out[k].pose_fit_rotation_deg = held_out_fit_->RotationChangeDeg(static_cast<int>(k));
      out[k].pose_fit_center_change = held_out_fit_->CenterChange(static_cast<int>(k));
    }
    return out;
  }
  // `during` without pose refinement: the reference fits no held-out pose then, and neither do we.
  const int steps = options_.test_pose_fit == HeldOutPoseFit::kDuring ? 0 : options_.test_pose_steps;
  std::vector<ViewMetrics> out = Evaluate(test, steps > 0 ? "" : render_dir);
  if (steps == 0 || test.empty()) return out;
  Timer timer;
  const int n_train = static_cast<int>(scene_->train.size());
  std::vector<Rigid3d> initial;
  for (const TrainingView& v : test) initial.push_back(PoseOf(v.camera));
  PoseRefinerOptions po;
  po.rotation_lr = options_.test_pose_lr;
  po.translation_lr = options_.test_pose_lr * scene_->extent;
  // Held-out view 0 is the first image by name.
  po.fixed_view = options_.pose_gauge == PoseGauge::kFirstImage ? 0 : -1;
  PoseRefiner fit(initial, po);
  TrainStepConfig step;
  step.sh_degree = options_.sh_degree;
  step.background = options_.BackgroundColor();
  step.ssim_lambda = static_cast<float>(options_.ssim_lambda);
  step.opacity_reg = step.scale_reg = 0.f;  // only the view gradient is used; Gaussians stay frozen
  std::vector<TrainingView> fitted_views;
  for (size_t k = 0; k < test.size(); ++k) {
    step.image_index = n_train + static_cast<int>(k);
    RenderCamera camera = InputPoseCamera(test[k]);  // from the SfM pose, with its camera's refined intrinsics
    backend_->SetTrainingCamera(step.image_index, camera);
    const bool gauge = po.fixed_view == static_cast<int>(k);  // fixed: its steps would change nothing
    for (int s = 0; s < (gauge ? 0 : steps); ++s) {
      backend_->TrainStep(step);
      if (!fit.Step(static_cast<int>(k), backend_->ReadViewMatrixGradient(), ExponentialDecayLr(1.0, 0.01, s, steps))
               .empty()) {
        camera = WithPose(camera, fit.Pose(static_cast<int>(k)));
        backend_->SetTrainingCamera(step.image_index, camera);
      }
    }
    held_out_poses_[k] = fit.Pose(static_cast<int>(k));
    TrainingView fitted;
    fitted.name = test[k].name;
    fitted.camera = camera;
    fitted.rgb = test[k].rgb;
    fitted_views.push_back(std::move(fitted));
  }
  const std::vector<ViewMetrics> after = Evaluate(fitted_views, render_dir);
  for (size_t k = 0; k < out.size(); ++k) {
    out[k].psnr_pose_fit = after[k].psnr;
    out[k].ssim_pose_fit = after[k].ssim;
    out[k].pose_fit_rotation_deg = fit.RotationChangeDeg(static_cast<int>(k));
    out[k].pose_fit_center_change = fit.CenterChange(static_cast<int>(k));
  }
  LOG(INFO) << "Fitted " << test.size() << " held-out poses (" << steps << " steps each, Gaussians frozen) in "
            << timer.ElapsedSeconds() << " s";
  return out;
}

}  // namespace salientgs
