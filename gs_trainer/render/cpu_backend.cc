// The CPU reference backend: the math of gs_trainer/render/cpu/*.h behind the
// Backend interface, in float or double. Multi-threaded with OpenMP.
#include <cmath>

#include "colmap_ext/util/logging.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/render/cpu/adam.h"
#include "gs_trainer/render/cpu/importance.h"
#include "gs_trainer/render/cpu/noise.h"
#include "gs_trainer/render/cpu/rasterize.h"
#include "gs_trainer/render/cpu/reprojection.h"
#include "gs_trainer/render/cpu/ssim.h"

namespace salientgs {
namespace {

using cpu::CameraT;
using cpu::ParamArrays;

template <typename T>
class CpuBackend final : public Backend {
 public:
  std::string Name() const override { return sizeof(T) == 8 ? "cpu (double)" : "cpu"; }

  void Initialize(const GaussianParams& params, int64_t capacity) override {
    params.CheckShapes();
    THROW_CHECK_MSG(capacity >= static_cast<int64_t>(params.Size()),
                    "capacity " << capacity << " is below the initial count " << params.Size());
    capacity_ = capacity;
    params_ = ParamArrays<T>::From(params);
    ResetState(params_.Size());
    steps_.fill(0);
  }

  void SetTrainingImages(const std::vector<RenderCamera>& cameras,
                         const std::vector<const float*>& images) override {
    THROW_CHECK_EQ(cameras.size(), images.size());
    cameras_ = cameras;
    images_.resize(images.size());
    for (size_t i = 0; i < images.size(); ++i) {
      const size_t n = static_cast<size_t>(cameras[i].width) * cameras[i].height * 3;
      images_[i].assign(images[i], images[i] + n);
    }
  }

  void SetTrainingCamera(int index, const RenderCamera& camera) override {
    THROW_CHECK_MSG(index >= 0 && index < static_cast<int>(cameras_.size()), "camera index " << index);
    THROW_CHECK(camera.width == cameras_[index].width && camera.height == cameras_[index].height);
    cameras_[index] = camera;
  }

  void SetTrainingObservations(const std::vector<std::vector<ReprojectionObservation>>& observations) override {
    THROW_CHECK_EQ(observations.size(), cameras_.size());
    points_observed_ = CheckObservedPoints(observations, static_cast<int64_t>(track_points_.size() / 3));
    observations_ = observations;
  }

  void SetTrackPoints(const std::vector<float>& xyz) override {
    THROW_CHECK_MSG(xyz.size() % 3 == 0, "track points [P*3], got " << xyz.size() << " values");
    CheckTrackPointsCoverObservations(static_cast<int64_t>(xyz.size() / 3), points_observed_);
    track_points_.assign(xyz.begin(), xyz.end());
    track_grad_.assign(xyz.size(), T(0));
    track_m_.assign(xyz.size(), T(0));
    track_v_.assign(xyz.size(), T(0));
    track_steps_ = 0;
  }

  void TrackPointAdamStep(const TrackPointAdamConfig& cfg) override {
    const cpu::AdamScalars a = cpu::AdamScalars::Make(cfg.lr, cfg.beta1, cfg.beta2, cfg.eps, ++track_steps_);
    cpu::AdamUpdate(track_points_.data(), track_grad_.data(), track_m_.data(), track_v_.data(),
                    static_cast<int64_t>(track_points_.size()),
                    [&](int64_t) -> const cpu::AdamScalars& { return a; });
  }

  void ReadTrackPointState(TrackPointState* state) const override {
    state->xyz.assign(track_points_.begin(), track_points_.end());
    state->m.assign(track_m_.begin(), track_m_.end());
    state->v.assign(track_v_.begin(), track_v_.end());
    state->steps = track_steps_;
  }

  void WriteTrackPointState(const TrackPointState& state) override {
    THROW_CHECK_MSG(state.xyz.size() == track_points_.size() && state.m.size() == track_points_.size() &&
                        state.v.size() == track_points_.size(),
                    "track point state for " << state.xyz.size() / 3 << " points, the scene has "
                                             << track_points_.size() / 3);
    track_points_.assign(state.xyz.begin(), state.xyz.end());
    track_m_.assign(state.m.begin(), state.m.end());
    track_v_.assign(state.v.begin(), state.v.end());
    track_steps_ = state.steps;
  }

  void TrainStep(const TrainStepConfig& cfg) override {
    THROW_CHECK_MSG(cfg.image_index >= 0 && cfg.image_index < static_cast<int>(cameras_.size()),
                    "training image index " << cfg.image_index);
    const RenderCamera& camera = cameras_[cfg.image_index];
    const CameraT<T> cam = CameraT<T>::From(camera);
    const std::array<T, 3> bg = {T(cfg.background[0]), T(cfg.background[1]), T(cfg.background[2])};
    cpu::RenderForward(params_, cam, cfg.sh_degree, bg, settings_, &state_);
    std::vector<T> v_rgb;
    const cpu::PhotometricLossResult<T> loss = cpu::PhotometricLoss<T>(
        state_.rgb.data(), images_[cfg.image_index].data(), camera.width, camera.height,
        T(cfg.ssim_lambda), &v_rgb);
    cpu::RenderBackward(params_, cam, state_, v_rgb.data(), static_cast<const T*>(nullptr), &grads_,
                        &v_camera_);
    // MCMC regularisers on the activated opacities and scales of every Gaussian.
    const int64_t n = params_.Size();
    double opacity_sum = 0, scale_sum = 0;
    if (n > 0) {
      const T wo = T(cfg.opacity_reg / n), ws = T(cfg.scale_reg / (3.0 * n));
#pragma omp parallel for schedule(static) reduction(+ : opacity_sum, scale_sum)
      for (int64_t i = 0; i < n; ++i) {
        const T o = cpu::Sigmoid(params_.opacity_logits[i]);
        opacity_sum += o;
        grads_.opacity_logits[i] += wo * o * (T(1) - o);
        for (int a = 0; a < 3; ++a) {
          const T s = std::exp(params_.log_scales[i * 3 + a]);
          scale_sum += s;
          grads_.log_scales[i * 3 + a] += ws * s;
        }
      }
    }
    stats_.l1 = loss.l1;
    stats_.ssim = loss.ssim;
    stats_.loss = loss.loss;
    if (n > 0) stats_.loss += cfg.opacity_reg * opacity_sum / n + cfg.scale_reg * scale_sum / (3.0 * n);
    stats_.reprojection_error = 0;
    std::fill(track_grad_.begin(), track_grad_.end(), T(0));
    if (cfg.reprojection_weight > 0.f && cfg.image_index < static_cast<int>(observations_.size())) {
      const cpu::ReprojectionResult r = cpu::ReprojectionLoss<T>(
          cam, observations_[cfg.image_index], track_points_, T(cfg.reprojection_weight), cfg.reprojection_loss,
          T(cfg.huber_delta), &v_camera_, cfg.track_point_gradients ? &track_grad_ : nullptr);
      stats_.reprojection_error = r.mean_distance;
      stats_.loss += cfg.reprojection_weight * r.mean_penalty;
    }
  }

  void AdamStep(const AdamConfig& cfg) override {
    THROW_CHECK_MSG(grads_.Size() == params_.Size(), "AdamStep without gradients for the current population");
    std::array<cpu::AdamScalars, kNumParamGroups> a;
    for (int g = 0; g < kNumParamGroups; ++g) {
      ++steps_[g];
      a[g] = cpu::AdamScalars::Make(cfg.lr[g], cfg.beta1, cfg.beta2, cfg.eps, steps_[g]);
    }
    const int64_t n = params_.Size();
    auto update = [&](std::vector<T>& p, std::vector<T>& g, std::vector<T>& m, std::vector<T>& v,
                      int64_t count, ParamGroup group) {
      const cpu::AdamScalars& s = a[static_cast<int>(group)];
      cpu::AdamUpdate(p.data(), g.data(), m.data(), v.data(), count, [&](int64_t) -> const cpu::AdamScalars& { return s; });
    };
    update(params_.means, grads_.means, m_.means, v_.means, n * 3, ParamGroup::kMeans);
    update(params_.log_scales, grads_.log_scales, m_.log_scales, v_.log_scales, n * 3, ParamGroup::kLogScales);
    update(params_.quats, grads_.quats, m_.quats, v_.quats, n * 4, ParamGroup::kQuats);
    update(params_.opacity_logits, grads_.opacity_logits, m_.opacity_logits, v_.opacity_logits, n,
           ParamGroup::kOpacity);
    const int64_t K = params_.K();
    const cpu::AdamScalars& dc = a[static_cast<int>(ParamGroup::kShDc)];
    const cpu::AdamScalars& rest = a[static_cast<int>(ParamGroup::kShRest)];
    cpu::AdamUpdate(params_.sh.data(), grads_.sh.data(), m_.sh.data(), v_.sh.data(), n * K * 3,
                    [&](int64_t j) -> const cpu::AdamScalars& { return (j / 3) % K == 0 ? dc : rest; });
  }

  void AddPositionNoise(const NoiseConfig& cfg) override {
    const int64_t n = params_.Size();
#pragma omp parallel for schedule(static)
    for (int64_t i = 0; i < n; ++i) {
      const T o = cpu::Sigmoid(params_.opacity_logits[i]);
      const T w = cpu::Sigmoid(-T(cfg.gate_k) * (o - T(cfg.gate_t))) * T(cfg.scale);
      const T* q = &params_.quats[i * 4];
      const T qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (!(qn > T(0))) continue;
      const cpu::Mat3<T> R = cpu::QuatToRotation(q[0] / qn, q[1] / qn, q[2] / qn, q[3] / qn);
      cpu::Vec3<T> s2;
      for (int a = 0; a < 3; ++a) s2(a) = std::exp(T(2) * params_.log_scales[i * 3 + a]);
      const cpu::Mat3<T> cov = R * s2.asDiagonal() * R.transpose();
      cpu::Vec3<T> eps;
      for (int a = 0; a < 3; ++a) eps(a) = T(cpu::NoiseNormal(cfg.seed, cfg.counter, i, a));
      const cpu::Vec3<T> delta = cov * (w * eps);
      for (int a = 0; a < 3; ++a) params_.means[i * 3 + a] += delta(a);
    }
  }

  void ApplyPopulationUpdate(const PopulationUpdate& u) override {
    const int64_t old_n = params_.Size();
    THROW_CHECK_MSG(u.new_count >= old_n && u.new_count <= capacity_,
                    "population update to " << u.new_count << " Gaussians (count " << old_n
                                            << ", capacity " << capacity_ << ")");
    THROW_CHECK_EQ(u.updated.size(), u.new_opacity_logits.size());
    THROW_CHECK_EQ(u.updated.size(), u.log_scale_deltas.size());
    THROW_CHECK_EQ(u.copy_src.size(), u.copy_dst.size());
    const int64_t n = u.new_count;
    params_.Resize(n);
    m_.Resize(n);
    v_.Resize(n);
    auto check = [&](int64_t i) { THROW_CHECK_MSG(i >= 0 && i < n, "Gaussian index " << i << " out of range"); };
    for (size_t j = 0; j < u.updated.size(); ++j) {
      const int64_t i = u.updated[j];
      check(i);
      params_.opacity_logits[i] = T(u.new_opacity_logits[j]);
      for (int a = 0; a < 3; ++a) params_.log_scales[i * 3 + a] += T(u.log_scale_deltas[j]);
    }
    const int64_t K = params_.K();
    for (size_t j = 0; j < u.copy_src.size(); ++j) {
      const int64_t s = u.copy_src[j], d = u.copy_dst[j];
      check(s);
      check(d);
      CopyRow(params_, s, d, K);
    }
    for (int64_t i : u.reset_moments) {
      check(i);
      ZeroRow(&m_, i, K);
      ZeroRow(&v_, i, K);
    }
    grads_.Resize(0);
  }

  int64_t Count() const override { return params_.Size(); }
  int64_t Capacity() const override { return capacity_; }
  StepStats LastStepStats() const override { return stats_; }

  void ReadOpacities(std::vector<float>* opacities) const override {
    opacities->resize(params_.Size());
    for (int64_t i = 0; i < params_.Size(); ++i)
      (*opacities)[i] = static_cast<float>(cpu::Sigmoid(params_.opacity_logits[i]));
  }
  void ReadParameters(GaussianParams* params) const override { *params = params_.ToFloat(params_.Size()); }
  void ReadGradients(GaussianParams* grads) const override { *grads = grads_.ToFloat(grads_.Size()); }
  CameraGradient ReadCameraGradient() const override {
    CameraGradient out;
    for (int i = 0; i < 16; ++i) out.viewmat[i] = static_cast<float>(v_camera_.viewmat[i]);
    for (int i = 0; i < 4; ++i) out.intrinsics[i] = static_cast<float>(v_camera_.intrinsics[i]);
    return out;
  }
  void ReadOptimizerState(OptimizerState* state) const override {
    state->m = m_.ToFloat(params_.Size());
    state->v = v_.ToFloat(params_.Size());
    state->steps = steps_;
  }
  void WriteOptimizerState(const OptimizerState& state) override {
    state.m.CheckShapes();
    state.v.CheckShapes();
    THROW_CHECK_MSG(static_cast<int64_t>(state.m.Size()) == params_.Size() &&
                        static_cast<int64_t>(state.v.Size()) == params_.Size(),
                    "optimizer state for " << state.m.Size() << " Gaussians, model has " << params_.Size());
    m_ = ParamArrays<T>::From(state.m);
    v_ = ParamArrays<T>::From(state.v);
    steps_ = state.steps;
  }

  int64_t CountNonFinite() const override {
    int64_t bad = 0;
    for (const auto* v : {&params_.means, &params_.log_scales, &params_.quats, &params_.opacity_logits, &params_.sh})
      for (T x : *v) bad += std::isfinite(x) ? 0 : 1;
    return bad;
  }

  void Render(const RenderCamera& camera, int sh_degree, const std::array<float, 3>& background,
              RenderOutput* out) override {
    const std::array<T, 3> bg = {T(background[0]), T(background[1]), T(background[2])};
    cpu::RenderState<T> st;
    cpu::RenderForward(params_, CameraT<T>::From(camera), sh_degree, bg, settings_, &st);
    out->width = camera.width;
    out->height = camera.height;
    out->rgb.assign(st.rgb.begin(), st.rgb.end());
    out->alpha.assign(st.alpha.begin(), st.alpha.end());
    out->num_visible = st.num_visible;
  }

  void RenderBackward(const RenderCamera& camera, int sh_degree, const std::array<float, 3>& background,
                      const float* v_rgb, const float* v_alpha) override {
    const std::array<T, 3> bg = {T(background[0]), T(background[1]), T(background[2])};
    const CameraT<T> cam = CameraT<T>::From(camera);
    cpu::RenderForward(params_, cam, sh_degree, bg, settings_, &state_);
    const size_t np = static_cast<size_t>(camera.width) * camera.height;
    std::vector<T> vr(v_rgb, v_rgb + np * 3), va;
    if (v_alpha) va.assign(v_alpha, v_alpha + np);
    cpu::RenderBackward(params_, cam, state_, vr.data(), v_alpha ? va.data() : nullptr, &grads_, &v_camera_);
  }

  void AccumulateImportance(const RenderCamera& camera, int sh_degree, const std::array<float, 3>& background,
                            const float* phi_hi, const float* phi_lo, ImportanceAttribution attribution,
                            ViewAccumulation* out) override {
    const std::array<T, 3> bg = {T(background[0]), T(background[1]), T(background[2])};
    cpu::RenderState<T> st;
    cpu::RenderForward(params_, CameraT<T>::From(camera), sh_degree, bg, settings_, &st);
    cpu::AccumulationSums sums;
    cpu::AccumulateImportance(st, phi_hi, phi_lo, attribution == ImportanceAttribution::kBlendWeight, &sums);
    out->sum_phi_hi = std::move(sums.w_phi_hi);
    out->sum_phi_lo = std::move(sums.w_phi_lo);
    out->sum_weight = std::move(sums.w);
    out->footprint = std::move(sums.footprint);
  }

  int64_t PeakDeviceMemoryBytes() const override { return 0; }

 private:
  void ResetState(int64_t n) {
    m_ = ParamArrays<T>();
    m_.sh_degree = params_.sh_degree;
    m_.Resize(n);
    v_ = m_;
    grads_ = ParamArrays<T>();
    grads_.sh_degree = params_.sh_degree;
  }
  static void CopyRow(ParamArrays<T>& p, int64_t s, int64_t d, int64_t K) {
    for (int a = 0; a < 3; ++a) {
      p.means[d * 3 + a] = p.means[s * 3 + a];
      p.log_scales[d * 3 + a] = p.log_scales[s * 3 + a];
    }
    for (int a = 0; a < 4; ++a) p.quats[d * 4 + a] = p.quats[s * 4 + a];
    p.opacity_logits[d] = p.opacity_logits[s];
    for (int64_t a = 0; a < K * 3; ++a) p.sh[d * K * 3 + a] = p.sh[s * K * 3 + a];
  }
  static void ZeroRow(ParamArrays<T>* p, int64_t i, int64_t K) {
    for (int a = 0; a < 3; ++a) p->means[i * 3 + a] = p->log_scales[i * 3 + a] = T(0);
    for (int a = 0; a < 4; ++a) p->quats[i * 4 + a] = T(0);
    p->opacity_logits[i] = T(0);
    for (int64_t a = 0; a < K * 3; ++a) p->sh[i * K * 3 + a] = T(0);
  }

  int64_t capacity_ = 0;
  ParamArrays<T> params_, grads_, m_, v_;
  std::array<int64_t, kNumParamGroups> steps_ = {0, 0, 0, 0, 0, 0};
  std::vector<RenderCamera> cameras_;
  std::vector<std::vector<T>> images_;
  cpu::RasterSettings settings_;
  cpu::RenderState<T> state_;
  cpu::CameraGrad<T> v_camera_;
  std::vector<std::vector<ReprojectionObservation>> observations_;
  std::vector<T> track_points_, track_grad_, track_m_, track_v_;  // [P*3]
  int64_t track_steps_ = 0;
  int64_t points_observed_ = 0;  // the track points the observations refer to
  StepStats stats_;
};

}  // namespace

std::unique_ptr<Backend> CreateCpuBackend(bool double_precision) {
  if (double_precision) return std::make_unique<CpuBackend<double>>();
  return std::make_unique<CpuBackend<float>>();
}

}  // namespace salientgs
