// The CUDA backend: thin orchestration of the cuda/ launchers behind the Backend interface.
// The math is the CPU backend's (gs_trainer/render/cpu/*.h); tests/cuda holds the two equal.
#include "gs_trainer/render/cuda_backend.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "colmap_ext/util/logging.h"
#include "cuda/include/gs_cuda/adam.h"
#include "cuda/include/gs_cuda/device.h"
#include "cuda/include/gs_cuda/loss.h"
#include "cuda/include/gs_cuda/mcmc.h"
#include "cuda/include/gs_cuda/numeric_guard.h"
#include "cuda/include/gs_cuda/projection.h"
#include "cuda/include/gs_cuda/rasterize.h"
#include "cuda/include/gs_cuda/sh.h"

namespace salientgs {
namespace {

cuda::RasterCamera ToRasterCamera(const RenderCamera& c) {
  cuda::RasterCamera r;
  for (int k = 0; k < 12; ++k) r.viewmat[k] = c.cam_from_world[k];
  r.fx = c.fx;
  r.fy = c.fy;
  r.cx = c.cx;
  r.cy = c.cy;
  r.width = c.width;
  r.height = c.height;
  r.near_plane = c.near_plane;
  r.far_plane = c.far_plane;
  return r;
}

void CheckCamera(const RenderCamera& c) {
  THROW_CHECK_MSG(c.width > 0 && c.height > 0 && c.fx > 0 && c.fy > 0,
                  "render camera " << c.width << "x" << c.height << " with fx " << c.fx << ", fy " << c.fy);
}

cuda::AdamScalars MakeAdam(const AdamConfig& cfg, int group, int64_t step) {
  cuda::AdamScalars a;
  a.lr = cfg.lr[group];
  a.beta1 = cfg.beta1;
  a.beta2 = cfg.beta2;
  a.eps = cfg.eps;
  a.bias_correction1 = static_cast<float>(1.0 - std::pow(static_cast<double>(cfg.beta1), static_cast<double>(step)));
  a.bias_correction2 = static_cast<float>(1.0 - std::pow(static_cast<double>(cfg.beta2), static_cast<double>(step)));
  return a;
}

}  // namespace

// ---- Blocks ---------------------------------------------------------------------------------

void CudaBackend::Blocks::Allocate(int64_t capacity, int num_coeffs) {
  means.Resize(capacity * 3);
  log_scales.Resize(capacity * 3);
  quats.Resize(capacity * 4);
  opacity_logits.Resize(capacity);
  sh.Resize(capacity * num_coeffs * 3);
}

void CudaBackend::Blocks::Zero(int64_t count, int num_coeffs, cudaStream_t stream) {
  auto zero = [&](cuda::DeviceBuffer<float>& b, int64_t n) {
    if (n > 0) CUDA_CHECK(cudaMemsetAsync(b.data(), 0, n * sizeof(float), stream));
  };
  zero(means, count * 3);
  zero(log_scales, count * 3);
  zero(quats, count * 4);
  zero(opacity_logits, count);
  zero(sh, count * num_coeffs * 3);
}

void CudaBackend::Blocks::Upload(const GaussianParams& p, cudaStream_t stream) {
  auto up = [&](cuda::DeviceBuffer<float>& b, const std::vector<float>& h) {
    THROW_CHECK_LE(h.size(), b.size());
    if (!h.empty()) CUDA_CHECK(cudaMemcpyAsync(b.data(), h.data(), h.size() * sizeof(float), cudaMemcpyHostToDevice, stream));
  };
  up(means, p.means);
  up(log_scales, p.log_scales);
  up(quats, p.quats);
  up(opacity_logits, p.opacity_logits);
  up(sh, p.sh);
  CUDA_CHECK(cudaStreamSynchronize(stream));
}

void CudaBackend::Blocks::Download(int64_t count, int sh_degree, cudaStream_t stream, GaussianParams* out) const {
  out->sh_degree = sh_degree;
  out->Resize(count);
  auto down = [&](const cuda::DeviceBuffer<float>& b, std::vector<float>& h) {
    if (!h.empty()) CUDA_CHECK(cudaMemcpyAsync(h.data(), b.data(), h.size() * sizeof(float), cudaMemcpyDeviceToHost, stream));
  };
  down(means, out->means);
  down(log_scales, out->log_scales);
  down(quats, out->quats);
  down(opacity_logits, out->opacity_logits);
  down(sh, out->sh);
  CUDA_CHECK(cudaStreamSynchronize(stream));
}

size_t CudaBackend::Blocks::Bytes() const {
  return (means.capacity() + log_scales.capacity() + quats.capacity() + opacity_logits.capacity() + sh.capacity()) *
         sizeof(float);
}

// ---- Setup ----------------------------------------------------------------------------------

CudaBackend::CudaBackend() {
  if (!cuda::DeviceAvailable()) THROW_ERROR("CUDA backend: " << cuda::DeviceDescription());
  CUDA_CHECK(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking));
  num_visible_.Resize(1);
  loss_sums_.Resize(6);
  v_camera_.Resize(cuda::kCameraGradientSize);
  v_camera_.ZeroAsync(stream_);
  loss_sums_.ZeroAsync(stream_);
}

CudaBackend::~CudaBackend() {
  if (stream_ != nullptr) {
    cudaStreamSynchronize(stream_);
    cudaStreamDestroy(stream_);
  }
}

std::string CudaBackend::Name() const { return "cuda (" + cuda::DeviceDescription() + ")"; }

void CudaBackend::Initialize(const GaussianParams& params, int64_t capacity) {
  params.CheckShapes();
  THROW_CHECK_MSG(capacity >= static_cast<int64_t>(params.Size()),
                  "capacity " << capacity << " is below the initial count " << params.Size());
  sh_degree_ = params.sh_degree;
  num_coeffs_ = params.K();
  capacity_ = capacity;
  count_ = static_cast<int64_t>(params.Size());
  try {
    for (Blocks* b : {&params_, &grads_, &m_, &v_}) b->Allocate(capacity, num_coeffs_);
    radii_.Resize(capacity * 2);
    for (auto* b : {&means2d_, &v_means2d_}) b->Resize(capacity * 2);
    for (auto* b : {&conics_, &colors_, &v_conics_, &v_colors_}) b->Resize(capacity * 3);
    for (auto* b : {&depths_, &opacities_, &v_opacities_}) b->Resize(capacity);
  } catch (const Error& e) {
    const double per_gaussian = (4.0 * (11 + 3 * num_coeffs_) + 4.0 * 17) / (1 << 20);
    THROW_ERROR("CUDA backend: cannot allocate device memory for " << capacity << " Gaussians (about "
                                                                   << per_gaussian * capacity << " MiB): " << e.what()
                                                                   << ". Lower --GsTrain.cap_max.");
  }
  params_.Upload(params, stream_);
  m_.Zero(capacity, num_coeffs_, stream_);
  v_.Zero(capacity, num_coeffs_, stream_);
  steps_.fill(0);
  grads_valid_ = false;
  peak_bytes_ = 0;
  UpdatePeakMemory();
}

void CudaBackend::SetTrainingImages(const std::vector<RenderCamera>& cameras, const std::vector<const float*>& images) {
  THROW_CHECK_EQ(cameras.size(), images.size());
  cameras_ = cameras;
  images_.clear();
  images_.resize(images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    CheckCamera(cameras[i]);
    images_[i].CopyFromHost(images[i], static_cast<size_t>(cameras[i].width) * cameras[i].height * 3, stream_);
  }
  UpdatePeakMemory();
}

void CudaBackend::SetTrainingObservations(const std::vector<std::vector<ReprojectionObservation>>& observations) {
  THROW_CHECK_EQ(observations.size(), cameras_.size());
  static_assert(sizeof(ReprojectionObservation) == sizeof(cuda::ReprojectionObservation) &&
                    offsetof(ReprojectionObservation, point) == offsetof(cuda::ReprojectionObservation, point),
                "observations are uploaded as cuda::ReprojectionObservation");
  points_observed_ = CheckObservedPoints(observations, static_cast<int64_t>(track_points_.size() / 3));
  observations_.resize(observations.size());
  observation_counts_.resize(observations.size());
  for (size_t i = 0; i < observations.size(); ++i) {
    observation_counts_[i] = static_cast<int>(observations[i].size());
    observations_[i].CopyFromHost(reinterpret_cast<const cuda::ReprojectionObservation*>(observations[i].data()),
                                  observations[i].size(), stream_);
  }
  UpdatePeakMemory();
}

void CudaBackend::SetTrackPoints(const std::vector<float>& xyz) {
  THROW_CHECK_MSG(xyz.size() % 3 == 0, "track points [P*3], got " << xyz.size() << " values");
  CheckTrackPointsCoverObservations(static_cast<int64_t>(xyz.size() / 3), points_observed_);
  track_points_.CopyFromHost(xyz.data(), xyz.size(), stream_);
  for (auto* b : {&track_grad_, &track_m_, &track_v_}) {
    b->Resize(xyz.size());
    b->ZeroAsync(stream_);
  }
  track_steps_ = 0;
  UpdatePeakMemory();
}

void CudaBackend::TrackPointAdamStep(const TrackPointAdamConfig& cfg) {
  AdamConfig adam;
  adam.beta1 = cfg.beta1;
  adam.beta2 = cfg.beta2;
  adam.eps = cfg.eps;
  adam.lr.fill(cfg.lr);
  const cuda::AdamScalars a = MakeAdam(adam, 0, ++track_steps_);
  cuda::AdamStep(static_cast<int64_t>(track_points_.size()), track_points_.data(), track_grad_.data(),
                 track_m_.data(), track_v_.data(), a, 0, 0, a, stream_);
}

void CudaBackend::ReadTrackPointState(TrackPointState* state) const {
  const size_t n = track_points_.size();
  state->xyz.resize(n);
  state->m.resize(n);
  state->v.resize(n);
  if (n > 0) {
    track_points_.CopyToHost(state->xyz.data(), n, stream_);
    track_m_.CopyToHost(state->m.data(), n, stream_);
    track_v_.CopyToHost(state->v.data(), n, stream_);
  }
  CUDA_CHECK(cudaStreamSynchronize(stream_));
  state->steps = track_steps_;
}

void CudaBackend::WriteTrackPointState(const TrackPointState& state) {
  const size_t n = track_points_.size();
  THROW_CHECK_MSG(state.xyz.size() == n && state.m.size() == n && state.v.size() == n,
                  "track point state for " << state.xyz.size() / 3 << " points, the scene has " << n / 3);
  track_points_.CopyFromHost(state.xyz.data(), n, stream_);
  track_m_.CopyFromHost(state.m.data(), n, stream_);
  track_v_.CopyFromHost(state.v.data(), n, stream_);
  track_steps_ = state.steps;
}

void CudaBackend::SetTrainingCamera(int index, const RenderCamera& camera) {
  THROW_CHECK_MSG(index >= 0 && index < static_cast<int>(cameras_.size()), "camera index " << index);
  THROW_CHECK(camera.width == cameras_[index].width && camera.height == cameras_[index].height);
  cameras_[index] = camera;
}

// ---- Rendering ------------------------------------------------------------------------------

cuda::DeviceGaussians CudaBackend::DeviceView() const {
  cuda::DeviceGaussians g;
  g.means = params_.means.data();
  g.quats = params_.quats.data();
  g.log_scales = params_.log_scales.data();
  g.opacity_logits = params_.opacity_logits.data();
  g.sh = params_.sh.data();
  g.num_sh_coeffs = num_coeffs_;
  g.num_gaussians = static_cast<int>(count_);
  return g;
}

cuda::DeviceGaussianGrads CudaBackend::GradView() {
  cuda::DeviceGaussianGrads g;
  g.v_means = grads_.means.data();
  g.v_quats = grads_.quats.data();
  g.v_log_scales = grads_.log_scales.data();
  g.v_opacity_logits = grads_.opacity_logits.data();
  g.v_sh = grads_.sh.data();
  return g;
}

void CudaBackend::EnsurePixelBuffers(int width, int height) {
  const size_t np = static_cast<size_t>(width) * height;
  image_.Resize(np * 3);
  v_image_.Resize(np * 3);
  alpha_.Resize(np);
  v_alpha_.Resize(np);
  final_t_.Resize(np);
  last_contributor_.Resize(np);
  ssim_partials_.Resize(np * 9);
}

// The rasterizer's inputs from the projected buffers of the current view (forward and backward share them).
cuda::RasterizeInputs CudaBackend::RasterizeInputsFor(int width, int height,
                                                      const std::array<float, 3>& background) const {
  cuda::RasterizeInputs in;
  in.means2d = means2d_.data();
  in.conics = conics_.data();
  in.opacities = opacities_.data();
  in.colors = colors_.data();
  in.tile_ranges = binner_.tile_ranges();
  in.gaussian_ids = binner_.gaussian_ids();
  in.width = width;
  in.height = height;
  for (int c = 0; c < 3; ++c) in.background[c] = background[c];
  return in;
}

void CudaBackend::RenderForwardInternal(const RenderCamera& camera, int sh_degree,
                                        const std::array<float, 3>& background) {
  CheckCamera(camera);
  THROW_CHECK_MSG(sh_degree >= 0 && sh_degree <= sh_degree_,
                  "SH degree " << sh_degree << " above the stored degree " << sh_degree_);
  last_camera_ = ToRasterCamera(camera);
  last_sh_degree_ = sh_degree;
  last_background_ = background;
  EnsurePixelBuffers(camera.width, camera.height);
  const cuda::DeviceGaussians g = DeviceView();
  cuda::ProjectedGaussians proj;
  proj.radii = radii_.data();
  proj.means2d = means2d_.data();
  proj.depths = depths_.data();
  proj.conics = conics_.data();
  proj.opacities = opacities_.data();
  proj.num_visible = num_visible_.data();
  num_visible_.ZeroAsync(stream_);
  cuda::ProjectionForward(g, last_camera_, proj, stream_);
  cuda::ShForward(g, last_camera_, sh_degree, radii_.data(), colors_.data(), stream_);
  binner_.Bin(g.num_gaussians, radii_.data(), means2d_.data(), depths_.data(), camera.width, camera.height,
              stream_);
  const cuda::RasterizeInputs in = RasterizeInputsFor(camera.width, camera.height, background);
  cuda::RasterizeOutputs out;
  out.image = image_.data();
  out.alpha = alpha_.data();
  out.final_transmittance = final_t_.data();
  out.last_contributor = last_contributor_.data();
  cuda::RasterizeForward(in, out, stream_);
}

void CudaBackend::RenderBackwardInternal(const float* v_alpha_device) {
  const int64_t n = count_;
  grads_.Zero(n, num_coeffs_, stream_);
  v_camera_.ZeroAsync(stream_);
  if (n > 0) {
    CUDA_CHECK(cudaMemsetAsync(v_means2d_.data(), 0, n * 2 * sizeof(float), stream_));
    CUDA_CHECK(cudaMemsetAsync(v_conics_.data(), 0, n * 3 * sizeof(float), stream_));
    CUDA_CHECK(cudaMemsetAsync(v_opacities_.data(), 0, n * sizeof(float), stream_));
    CUDA_CHECK(cudaMemsetAsync(v_colors_.data(), 0, n * 3 * sizeof(float), stream_));
  }
  const cuda::RasterizeInputs in = RasterizeInputsFor(last_camera_.width, last_camera_.height, last_background_);
  cuda::RasterizeGradients rg;
  rg.v_means2d = v_means2d_.data();
  rg.v_conics = v_conics_.data();
  rg.v_opacities = v_opacities_.data();
  rg.v_colors = v_colors_.data();
  cuda::RasterizeBackward(in, final_t_.data(), last_contributor_.data(), v_image_.data(), v_alpha_device, rg,
                          stream_);
  const cuda::DeviceGaussians g = DeviceView();
  const cuda::DeviceGaussianGrads grads = GradView();
  cuda::ShBackward(g, last_camera_, last_sh_degree_, radii_.data(), v_colors_.data(), grads, v_camera_.data(),
                   stream_);
  cuda::ProjectedGradients pg;
  pg.v_means2d = v_means2d_.data();
  pg.v_conics = v_conics_.data();
  pg.v_opacities = v_opacities_.data();
  cuda::ProjectionBackward(g, last_camera_, radii_.data(), pg, grads, v_camera_.data(), stream_);
  grads_valid_ = true;
}

void CudaBackend::Render(const RenderCamera& camera, int sh_degree, const std::array<float, 3>& background,
                         RenderOutput* out) {
  RenderForwardInternal(camera, sh_degree, background);
  const size_t np = static_cast<size_t>(camera.width) * camera.height;
  out->width = camera.width;
  out->height = camera.height;
  out->rgb.resize(np * 3);
  out->alpha.resize(np);
  image_.CopyToHost(out->rgb.data(), np * 3, stream_);
  alpha_.CopyToHost(out->alpha.data(), np, stream_);
  int visible = 0;
  num_visible_.CopyToHost(&visible, 1, stream_);
  out->num_visible = visible;
  UpdatePeakMemory();
}

void CudaBackend::RenderBackward(const RenderCamera& camera, int sh_degree, const std::array<float, 3>& background,
                                 const float* v_rgb, const float* v_alpha) {
  RenderForwardInternal(camera, sh_degree, background);
  const size_t np = static_cast<size_t>(camera.width) * camera.height;
  CUDA_CHECK(cudaMemcpyAsync(v_image_.data(), v_rgb, np * 3 * sizeof(float), cudaMemcpyHostToDevice, stream_));
  if (v_alpha != nullptr) {
    CUDA_CHECK(cudaMemcpyAsync(v_alpha_.data(), v_alpha, np * sizeof(float), cudaMemcpyHostToDevice, stream_));
  }
  RenderBackwardInternal(v_alpha != nullptr ? v_alpha_.data() : nullptr);
  CUDA_CHECK(cudaStreamSynchronize(stream_));  // the host buffers may go away after we return
  UpdatePeakMemory();
}

void CudaBackend::AccumulateImportance(const RenderCamera& camera, int sh_degree,
                                       const std::array<float, 3>& background, const float* phi_hi,
                                       const float* phi_lo, ImportanceAttribution attribution,
                                       ViewAccumulation* out) {
  RenderForwardInternal(camera, sh_degree, background);
  const size_t np = static_cast<size_t>(camera.width) * camera.height;
  const int64_t n = count_;
  // phi maps ride in the (idle outside TrainStep) v_image_ buffer: [0, np) hi, [np, 2 np) lo.
  CUDA_CHECK(cudaMemcpyAsync(v_image_.data(), phi_hi, np * sizeof(float), cudaMemcpyHostToDevice, stream_));
  CUDA_CHECK(cudaMemcpyAsync(v_image_.data() + np, phi_lo, np * sizeof(float), cudaMemcpyHostToDevice, stream_));
  importance_sums_.Resize(static_cast<size_t>(std::max<int64_t>(n, 1)) * 3);
  importance_sums_.ZeroAsync(stream_);
  cuda::AccumulateImportance(RasterizeInputsFor(camera.width, camera.height, background), v_image_.data(),
                             v_image_.data() + np, attribution == ImportanceAttribution::kBlendWeight,
                             importance_sums_.data(), stream_);
  std::vector<float> sums(static_cast<size_t>(n) * 3);
  std::vector<int> radii(static_cast<size_t>(n) * 2);
  if (n > 0) {
    importance_sums_.CopyToHost(sums.data(), sums.size(), stream_);
    radii_.CopyToHost(radii.data(), radii.size(), stream_);
  }
  CUDA_CHECK(cudaStreamSynchronize(stream_));  // the phi maps are the caller's host memory
  out->Resize(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    out->sum_phi_hi[i] = sums[3 * i];
    out->sum_phi_lo[i] = sums[3 * i + 1];
    out->sum_weight[i] = sums[3 * i + 2];
    out->footprint[i] = static_cast<double>(radii[2 * i]) * static_cast<double>(radii[2 * i + 1]);  // 0 when culled
  }
  UpdatePeakMemory();
}

// ---- Training -------------------------------------------------------------------------------

void CudaBackend::TrainStep(const TrainStepConfig& cfg) {
  THROW_CHECK_MSG(cfg.image_index >= 0 && cfg.image_index < static_cast<int>(cameras_.size()),
                  "training image index " << cfg.image_index);
  const RenderCamera& camera = cameras_[cfg.image_index];
  RenderForwardInternal(camera, cfg.sh_degree, cfg.background);
  const int w = camera.width, h = camera.height;
  const int64_t values = 3ll * w * h;
  const int64_t windows = 3ll * (w - 2 * cuda::kSsimRadius) * (h - 2 * cuda::kSsimRadius);
  const float* target = images_[cfg.image_index].data();
  loss_sums_.ZeroAsync(stream_);
  v_image_.ZeroAsync(stream_);
  cuda::L1Loss(image_.data(), target, w, h, static_cast<float>((1.0 - cfg.ssim_lambda) / values), loss_sums_.data(),
               v_image_.data(), stream_);
  cuda::SsimForward(image_.data(), target, w, h, loss_sums_.data() + 1, ssim_partials_.data(), stream_);
  cuda::SsimBackward(image_.data(), target, w, h, ssim_partials_.data(),
                     static_cast<float>(-cfg.ssim_lambda / windows), v_image_.data(), stream_);
  RenderBackwardInternal(nullptr);
  if (count_ > 0) {
    cuda::RegularizerLoss(static_cast<int>(count_), params_.opacity_logits.data(), params_.log_scales.data(),
                          static_cast<float>(cfg.opacity_reg / count_),
                          static_cast<float>(cfg.scale_reg / (3.0 * count_)), loss_sums_.data() + 2,
                          loss_sums_.data() + 3, grads_.opacity_logits.data(), grads_.log_scales.data(), stream_);
  }
  last_observations_ = 0;
  if (!track_grad_.empty()) track_grad_.ZeroAsync(stream_);
  if (cfg.reprojection_weight > 0.f && cfg.image_index < static_cast<int>(observations_.size())) {
    last_observations_ = observation_counts_[cfg.image_index];
    cuda::ReprojectionTerm term;
    term.weight = cfg.reprojection_weight;
    term.penalty = cfg.reprojection_loss == ReprojectionLossType::kHuber ? cuda::kReprojectionHuber
                                                                          : cuda::kReprojectionL2;
    term.huber_delta = cfg.huber_delta;
    term.epsilon = kReprojectionEpsilon;
    cuda::ReprojectionLoss(observations_[cfg.image_index].data(), last_observations_, track_points_.data(),
                           last_camera_, term, loss_sums_.data() + 4, v_camera_.data(),
                           cfg.track_point_gradients ? track_grad_.data() : nullptr, stream_);
  }
  last_cfg_ = cfg;
  last_pixels_ = values;
  last_ssim_windows_ = windows;
  last_count_ = count_;
  UpdatePeakMemory();
}

StepStats CudaBackend::LastStepStats() const {
  double sums[6] = {0, 0, 0, 0, 0, 0};
  loss_sums_.CopyToHost(sums, 6, stream_);
  StepStats s;
  if (last_pixels_ == 0) return s;
  s.l1 = sums[0] / last_pixels_;
  s.ssim = sums[1] / last_ssim_windows_;
  s.loss = (1.0 - last_cfg_.ssim_lambda) * s.l1 + last_cfg_.ssim_lambda * (1.0 - s.ssim);
  if (last_count_ > 0) {
    s.loss += last_cfg_.opacity_reg * sums[2] / last_count_ + last_cfg_.scale_reg * sums[3] / (3.0 * last_count_);
  }
  if (last_observations_ > 0) {
    s.reprojection_error = sums[4] / last_observations_;
    s.loss += last_cfg_.reprojection_weight * sums[5] / last_observations_;
  }
  return s;
}

void CudaBackend::AdamStep(const AdamConfig& cfg) {
  THROW_CHECK_MSG(grads_valid_, "AdamStep without gradients for the current population");
  std::array<cuda::AdamScalars, kNumParamGroups> a;
  for (int g = 0; g < kNumParamGroups; ++g) a[g] = MakeAdam(cfg, g, ++steps_[g]);
  const int64_t n = count_;
  auto step = [&](cuda::DeviceBuffer<float>& p, cuda::DeviceBuffer<float>& g, cuda::DeviceBuffer<float>& m,
                  cuda::DeviceBuffer<float>& v, int64_t len, ParamGroup group) {
    const cuda::AdamScalars& s = a[static_cast<int>(group)];
    cuda::AdamStep(len, p.data(), g.data(), m.data(), v.data(), s, 0, 0, s, stream_);
  };
  step(params_.means, grads_.means, m_.means, v_.means, n * 3, ParamGroup::kMeans);
  step(params_.log_scales, grads_.log_scales, m_.log_scales, v_.log_scales, n * 3, ParamGroup::kLogScales);
  step(params_.quats, grads_.quats, m_.quats, v_.quats, n * 4, ParamGroup::kQuats);
  step(params_.opacity_logits, grads_.opacity_logits, m_.opacity_logits, v_.opacity_logits, n, ParamGroup::kOpacity);
  cuda::AdamStep(n * num_coeffs_ * 3, params_.sh.data(), grads_.sh.data(), m_.sh.data(), v_.sh.data(),
                 a[static_cast<int>(ParamGroup::kShRest)], num_coeffs_ * 3, 3, a[static_cast<int>(ParamGroup::kShDc)],
                 stream_);
}

void CudaBackend::AddPositionNoise(const NoiseConfig& cfg) {
  cuda::PositionNoiseParams p;
  p.scale = cfg.scale;
  p.gate_k = cfg.gate_k;
  p.gate_t = cfg.gate_t;
  p.seed = cfg.seed;
  p.counter = cfg.counter;
  cuda::AddPositionNoise(static_cast<int>(count_), p, params_.quats.data(), params_.log_scales.data(),
                         params_.opacity_logits.data(), params_.means.data(), stream_);
}

void CudaBackend::ApplyPopulationUpdate(const PopulationUpdate& u) {
  const int64_t old_n = count_;
  THROW_CHECK_MSG(u.new_count >= old_n && u.new_count <= capacity_,
                  "population update to " << u.new_count << " Gaussians (count " << old_n << ", capacity " << capacity_
                                          << ")");
  THROW_CHECK_EQ(u.updated.size(), u.new_opacity_logits.size());
  THROW_CHECK_EQ(u.updated.size(), u.log_scale_deltas.size());
  THROW_CHECK_EQ(u.copy_src.size(), u.copy_dst.size());
  const int64_t n = u.new_count;
  auto check = [&](const std::vector<int64_t>& idx) {
    for (int64_t i : idx) THROW_CHECK_MSG(i >= 0 && i < n, "Gaussian index " << i << " out of range");
  };
  check(u.updated);
  check(u.copy_src);
  check(u.copy_dst);
  check(u.reset_moments);
  count_ = n;
  // Index lists travel in one staging buffer per kind; each call is small (refine events only).
  cuda::DeviceBuffer<int64_t> updated, src, dst, reset;
  cuda::DeviceBuffer<float> logits, deltas;
  updated.CopyFromHost(u.updated, stream_);
  logits.CopyFromHost(u.new_opacity_logits, stream_);
  deltas.CopyFromHost(u.log_scale_deltas, stream_);
  src.CopyFromHost(u.copy_src, stream_);
  dst.CopyFromHost(u.copy_dst, stream_);
  reset.CopyFromHost(u.reset_moments, stream_);
  cuda::UpdateOpacityScale(static_cast<int>(u.updated.size()), updated.data(), logits.data(), deltas.data(),
                           params_.opacity_logits.data(), params_.log_scales.data(), stream_);
  const int copies = static_cast<int>(u.copy_src.size());
  cuda::CopyRows(copies, src.data(), dst.data(), 3, params_.means.data(), stream_);
  cuda::CopyRows(copies, src.data(), dst.data(), 3, params_.log_scales.data(), stream_);
  cuda::CopyRows(copies, src.data(), dst.data(), 4, params_.quats.data(), stream_);
  cuda::CopyRows(copies, src.data(), dst.data(), 1, params_.opacity_logits.data(), stream_);
  cuda::CopyRows(copies, src.data(), dst.data(), num_coeffs_ * 3, params_.sh.data(), stream_);
  const int resets = static_cast<int>(u.reset_moments.size());
  for (Blocks* b : {&m_, &v_}) {
    cuda::ZeroRows(resets, reset.data(), 3, b->means.data(), stream_);
    cuda::ZeroRows(resets, reset.data(), 3, b->log_scales.data(), stream_);
    cuda::ZeroRows(resets, reset.data(), 4, b->quats.data(), stream_);
    cuda::ZeroRows(resets, reset.data(), 1, b->opacity_logits.data(), stream_);
    cuda::ZeroRows(resets, reset.data(), num_coeffs_ * 3, b->sh.data(), stream_);
  }
  // Appended slots start with zero moments like the CPU backend's resize (then reset_moments).
  if (n > old_n) {
    for (Blocks* b : {&m_, &v_}) {
      auto zero_tail = [&](cuda::DeviceBuffer<float>& buf, int width) {
        CUDA_CHECK(cudaMemsetAsync(buf.data() + old_n * width, 0, (n - old_n) * width * sizeof(float), stream_));
      };
      zero_tail(b->means, 3);
      zero_tail(b->log_scales, 3);
      zero_tail(b->quats, 4);
      zero_tail(b->opacity_logits, 1);
      zero_tail(b->sh, num_coeffs_ * 3);
    }
  }
  CUDA_CHECK(cudaStreamSynchronize(stream_));  // the staging buffers die at scope end
  grads_valid_ = false;
}

// ---- Reads ----------------------------------------------------------------------------------

void CudaBackend::ReadOpacities(std::vector<float>* opacities) const {
  opacities->resize(count_);
  params_.opacity_logits.CopyToHost(opacities->data(), count_, stream_);
  for (float& o : *opacities) o = 1.f / (1.f + std::exp(-o));
}

void CudaBackend::ReadParameters(GaussianParams* params) const { params_.Download(count_, sh_degree_, stream_, params); }

void CudaBackend::ReadGradients(GaussianParams* grads) const {
  grads_.Download(grads_valid_ ? count_ : 0, sh_degree_, stream_, grads);
}

CameraGradient CudaBackend::ReadCameraGradient() const {
  static_assert(cuda::kViewMatrixGradientSize == 16 && cuda::kCameraGradientSize == 20, "layout of v_camera_");
  float buffer[cuda::kCameraGradientSize];
  v_camera_.CopyToHost(buffer, cuda::kCameraGradientSize, stream_);
  CameraGradient out;
  std::copy(buffer, buffer + 16, out.viewmat.begin());
  std::copy(buffer + 16, buffer + 20, out.intrinsics.begin());
  return out;
}

void CudaBackend::ReadOptimizerState(OptimizerState* state) const {
  m_.Download(count_, sh_degree_, stream_, &state->m);
  v_.Download(count_, sh_degree_, stream_, &state->v);
  state->steps = steps_;
}

void CudaBackend::WriteOptimizerState(const OptimizerState& state) {
  state.m.CheckShapes();
  state.v.CheckShapes();
  THROW_CHECK_MSG(static_cast<int64_t>(state.m.Size()) == count_ && static_cast<int64_t>(state.v.Size()) == count_ &&
                      state.m.sh_degree == sh_degree_ && state.v.sh_degree == sh_degree_,
                  "optimizer state for " << state.m.Size() << " Gaussians, model has " << count_);
  m_.Upload(state.m, stream_);
  v_.Upload(state.v, stream_);
  steps_ = state.steps;
}

int64_t CudaBackend::CountNonFinite() const {
  cuda::DeviceBuffer<unsigned long long> counter(1);
  counter.ZeroAsync(stream_);
  cuda::CountNonFinite(count_ * 3, params_.means.data(), counter.data(), stream_);
  cuda::CountNonFinite(count_ * 3, params_.log_scales.data(), counter.data(), stream_);
  cuda::CountNonFinite(count_ * 4, params_.quats.data(), counter.data(), stream_);
  cuda::CountNonFinite(count_, params_.opacity_logits.data(), counter.data(), stream_);
  cuda::CountNonFinite(count_ * num_coeffs_ * 3, params_.sh.data(), counter.data(), stream_);
  unsigned long long bad = 0;
  counter.CopyToHost(&bad, 1, stream_);
  return static_cast<int64_t>(bad);
}

void CudaBackend::UpdatePeakMemory() {
  size_t bytes = params_.Bytes() + grads_.Bytes() + m_.Bytes() + v_.Bytes() + binner_.AllocatedBytes();
  bytes += radii_.capacity() * sizeof(int) + last_contributor_.capacity() * sizeof(int);
  for (const auto* b : {&means2d_, &depths_, &conics_, &opacities_, &colors_, &v_means2d_, &v_conics_, &v_opacities_,
                        &v_colors_, &image_, &alpha_, &final_t_, &v_image_, &v_alpha_, &ssim_partials_}) {
    bytes += b->capacity() * sizeof(float);
  }
  for (const auto& img : images_) bytes += img.capacity() * sizeof(float);
  for (const auto& obs : observations_) bytes += obs.capacity() * sizeof(cuda::ReprojectionObservation);
  for (const auto* b : {&importance_sums_, &track_points_, &track_grad_, &track_m_, &track_v_})
    bytes += b->capacity() * sizeof(float);
  peak_bytes_ = std::max<int64_t>(peak_bytes_, static_cast<int64_t>(bytes));
}

std::unique_ptr<Backend> CreateCudaBackend() { return std::make_unique<CudaBackend>(); }

}  // namespace salientgs
