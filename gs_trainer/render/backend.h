// The trainer's compute backend: one interface, a CPU reference (cpu_backend.h,
// the executable specification) and a CUDA implementation (cuda_backend.h).
//
// Granularity: the backend OWNS the Gaussian parameters, their gradients, the
// Adam moments and the training images, so a training iteration on the GPU
// never round-trips through the host. The host (trainer, MCMC strategy) only
// sends small commands (a camera, learning rates, index lists) and reads back
// small things (the loss, opacities) when it needs them.
// The contract (shapes, conventions, who owns memory) is in docs/design/backend.md.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace salientgs {

// SH coefficients per colour channel for a degree: (deg + 1)^2.
inline int NumShCoeffs(int sh_degree) { return (sh_degree + 1) * (sh_degree + 1); }

// Gaussian parameters (or anything shaped like them: gradients, Adam moments)
// as host-side structure of arrays. All values are PRE-activation.
struct GaussianParams {
  int sh_degree = 3;                // max degree; K = NumShCoeffs(sh_degree)
  std::vector<float> means;         // [N*3] world xyz
  std::vector<float> log_scales;    // [N*3] log std-dev along the local axes
  std::vector<float> quats;         // [N*4] (w, x, y, z), unnormalised
  std::vector<float> opacity_logits;// [N]   logit of the opacity
  std::vector<float> sh;            // [N*K*3] sh[(i*K + k)*3 + c]: coefficient k, channel c;
                                    //         k = 0 is the DC band, k >= 1 the rest

  size_t Size() const { return opacity_logits.size(); }
  int K() const { return NumShCoeffs(sh_degree); }
  // Resizes every block to n Gaussians (new entries are 0).
  void Resize(size_t n);
  // Throws salientgs::Error when the block sizes disagree with Size() and K().
  void CheckShapes() const;
};

// A pinhole camera for rendering. World-to-camera: x_c = R x_w + t with the
// row-major `cam_from_world` = [R | t] (3x4, COLMAP's cam_from_world).
// OpenCV axes (+x right, +y down, +z forward). Pixel coordinates follow COLMAP:
// the centre of pixel (col, row) is at (col + 0.5, row + 0.5), and a camera
// point projects to u = fx*x/z + cx, v = fy*y/z + cy.
struct RenderCamera {
  std::array<float, 12> cam_from_world = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  float fx = 1, fy = 1, cx = 0, cy = 0;
  int width = 0, height = 0;
  float near_plane = 0.01f;
  float far_plane = 1e10f;
};

// A rendered image: rgb [H*W*3] row-major (row, col, channel) in linear [0,1]
// units (not clamped), alpha [H*W] = 1 - final transmittance.
struct RenderOutput {
  int width = 0, height = 0;
  std::vector<float> rgb;
  std::vector<float> alpha;
  int num_visible = 0;  // Gaussians with radius > 0 in this view
};

// The parameter groups, each with its own Adam learning rate.
enum class ParamGroup : int { kMeans = 0, kShDc, kShRest, kOpacity, kLogScales, kQuats };
constexpr int kNumParamGroups = 6;

struct AdamConfig {
  std::array<float, kNumParamGroups> lr = {1.6e-4f, 2.5e-3f, 1.25e-4f, 5e-2f, 5e-3f, 1e-3f};
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-15f;
};

// The Adam moments and per-group step counters (a step counter is never reset).
struct OptimizerState {
  GaussianParams m;  // first moments, same layout as the parameters
  GaussianParams v;  // second moments
  std::array<int64_t, kNumParamGroups> steps = {0, 0, 0, 0, 0, 0};
};

// One SfM observation of a view for the BA term of joint pose refinement: a
// keypoint (pixels of the training image, COLMAP's 0.5-centred convention,
// downscale applied) and the index of its track point (SetTrackPoints).
struct ReprojectionObservation {
  float x = 0, y = 0;
  int32_t point = 0;
};
// Checks every observation's point index against the `num_points` track points set and returns
// the number of points they need (the largest index + 1; 0 without observations).
int64_t CheckObservedPoints(const std::vector<std::vector<ReprojectionObservation>>& observations,
                            int64_t num_points);
// A new set of track points must still cover the observations already uploaded.
void CheckTrackPointsCoverObservations(int64_t num_points, int64_t points_observed);
// d = sqrt(|r|^2 + eps^2) keeps the distance differentiable at 0 (pixels).
constexpr float kReprojectionEpsilon = 1e-2f;

// The penalty of the BA term on a residual r = projection - keypoint (pixels),
// averaged over the view's M observations (points at z <= near add 0):
//   kL2:    rho(r) = sqrt(|r|^2 + eps^2), the Euclidean distance (the paper's text);
//   kHuber: rho(r) = h(r_x) + h(r_y), h(s) = s^2 / 2 for |s| <= delta, else
//           delta (|s| - delta / 2) (the released reference, delta = 1 px).
enum class ReprojectionLossType { kL2, kHuber };

// Everything one training iteration needs besides the camera index.
struct TrainStepConfig {
  int image_index = 0;      // a training image given to SetTrainingImages (and its camera)
  int sh_degree = 0;        // active SH degree (bands above it get zero gradient)
  std::array<float, 3> background = {0, 0, 0};
  float ssim_lambda = 0.2f; // L = (1-l) L1 + l (1 - SSIM) + regularisers
  float opacity_reg = 0.01f;// + opacity_reg * mean_i sigmoid(logit_i)
  float scale_reg = 0.01f;  // + scale_reg * mean_{i,axis} exp(log_scale)
  // + reprojection_weight * mean_j rho(r_j) over the view's observations
  // (SetTrainingObservations): the camera gradient sees it (lambda_BA), and the
  // track points' gradient when track_point_gradients is set.
  float reprojection_weight = 0.f;
  ReprojectionLossType reprojection_loss = ReprojectionLossType::kL2;
  float huber_delta = 1.f;  // pixels (kHuber)
  bool track_point_gradients = false;  // dL/dX of the track points for TrackPointAdamStep (else left 0)
};

struct StepStats {
  double loss = 0;  // total loss including the regularisers
  double l1 = 0;    // mean absolute error
  double ssim = 0;  // mean SSIM ("valid" windows)
  double reprojection_error = 0;  // mean reprojection distance in pixels (0: weight 0 or no observations)
};

// SGLD position noise (3DGS-MCMC): mu += Sigma (w eps), eps ~ N(0, I),
// w = sigmoid(-gate_k (o - gate_t)) * scale. scale = noise_lr * lr_means.
struct NoiseConfig {
  float scale = 0;
  float gate_k = 100.f;
  float gate_t = 0.005f;
  uint64_t seed = 0;     // eps from the counter-based generator in backend.md,
  uint64_t counter = 0;  // keyed by (seed, counter, gaussian, axis): CPU == GPU
};

// A change of the population (MCMC relocation / birth), applied in this order:
//  1. count := new_count (>= current count, <= capacity; appended slots are garbage until step 3);
//  2. for each j: opacity_logits[updated[j]] = new_opacity_logits[j],
//                 log_scales[updated[j]][0..2] += log_scale_deltas[j];
//  3. for each j: copy every parameter of copy_src[j] to copy_dst[j] (after step 2;
//                 sources are never destinations);
//  4. Adam m and v := 0 at every index of reset_moments (all groups).
// Gradients are undefined afterwards (the next TrainStep overwrites them).
struct PopulationUpdate {
  int64_t new_count = 0;
  std::vector<int64_t> updated;
  std::vector<float> new_opacity_logits;
  std::vector<float> log_scale_deltas;
  std::vector<int64_t> copy_src;
  std::vector<int64_t> copy_dst;
  std::vector<int64_t> reset_moments;
};

// Adam of the track points (one group).
struct TrackPointAdamConfig {
  float lr = 0;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-15f;
};

// The track points with their Adam moments and step counter (checkpoints).
struct TrackPointState {
  std::vector<float> xyz, m, v;  // [P*3]
  int64_t steps = 0;
};

// The gradient of the loss w.r.t. the camera of the last backward pass.
struct CameraGradient {
  // dL/d(viewmat): row-major 4x4 of [R t; 0 1] (row 3 is zero), as gsplat's v_viewmats.
  std::array<float, 16> viewmat{};
  // dL/d(fx, fy, cx, cy): the projected means, the EWA Jacobian (its FoV clamp
  // included) and the BA term.
  std::array<float, 4> intrinsics{};
};

// How a pixel's weights phi_hi / phi_lo are attributed to the Gaussians that
// colour it: every Gaussian the compositing walk composites gets the full
// weight (kHits, the released reference), or it is scaled by that Gaussian's
// blend weight T * alpha (kBlendWeight).
enum class ImportanceAttribution { kHits, kBlendWeight };

// What one importance accumulation over one view returns per Gaussian [N]
// (gs_trainer/strategy/importance_scores.h combines K of them).
struct ViewAccumulation {
  std::vector<double> sum_phi_hi;  // sum over the pixels it colours of w * phi_hi(p)
  std::vector<double> sum_phi_lo;  // sum of w * phi_lo(p)
  std::vector<double> sum_weight;  // sum of w (hits: the number of pixels; 0: not seen)
  std::vector<double> footprint;   // r_x * r_y of its screen box (0: culled)
  void Resize(size_t n);
  size_t Size() const { return sum_weight.size(); }
};

class Backend {
 public:
  virtual ~Backend() = default;

  // "cpu" or "cuda (<device name>)".
  virtual std::string Name() const = 0;

  // --- Setup -------------------------------------------------------------
  // Copies `params` in and allocates room for `capacity` >= params.Size()
  // Gaussians (parameters, gradients, Adam state, per-Gaussian scratch). Adam
  // moments are zeroed and step counters reset. Throws salientgs::Error on
  // failure (on the GPU: out of memory, naming the capacity to lower).
  virtual void Initialize(const GaussianParams& params, int64_t capacity) = 0;
  // Training cameras and their target images, index-aligned. Each image is
  // rgb [H*W*3] float in [0,1] (alpha already composited on the background),
  // H and W equal to its camera's. The backend keeps its own copy.
  virtual void SetTrainingImages(const std::vector<RenderCamera>& cameras,
                                 const std::vector<const float*>& images) = 0;
  // Replaces the pose/intrinsics of training camera `index` (pose refinement).
  virtual void SetTrainingCamera(int index, const RenderCamera& camera) = 0;
  // The SfM observations per training image (index-aligned with
  // SetTrainingImages; an empty list is allowed) for the BA term; their point
  // indices refer to SetTrackPoints, which must come first.
  virtual void SetTrainingObservations(const std::vector<std::vector<ReprojectionObservation>>& observations) = 0;
  // The world points [P*3] of the BA term's tracks; resets their Adam state.
  virtual void SetTrackPoints(const std::vector<float>& xyz) = 0;

  // --- Per iteration (no host synchronisation required) ------------------
  // Render training view cfg.image_index, evaluate the loss against its
  // image, back-propagate into the parameter gradients (overwritten, not
  // accumulated) and into the view-matrix gradient of that camera.
  virtual void TrainStep(const TrainStepConfig& cfg) = 0;
  // One Adam step on every group from the current gradients (count Gaussians).
  virtual void AdamStep(const AdamConfig& cfg) = 0;
  // SGLD noise on the means (after AdamStep).
  virtual void AddPositionNoise(const NoiseConfig& cfg) = 0;
  // Population change from the strategy (see PopulationUpdate).
  virtual void ApplyPopulationUpdate(const PopulationUpdate& update) = 0;
  // One Adam step of every track point from the dL/dX of the last TrainStep
  // (zero for points not observed there; the moments of all points decay, as
  // a dense optimiser's do). Free track points of the BA term.
  virtual void TrackPointAdamStep(const TrackPointAdamConfig& cfg) = 0;

  // --- Reads (synchronise) ----------------------------------------------
  virtual int64_t Count() const = 0;
  virtual int64_t Capacity() const = 0;
  // Loss terms of the last TrainStep.
  virtual StepStats LastStepStats() const = 0;
  // sigmoid(opacity_logits), [Count()].
  virtual void ReadOpacities(std::vector<float>* opacities) const = 0;
  virtual void ReadParameters(GaussianParams* params) const = 0;
  // Gradients of the last TrainStep/RenderBackward, w.r.t. the stored parameters.
  virtual void ReadGradients(GaussianParams* grads) const = 0;
  // dL/d(camera) of the last TrainStep/RenderBackward (one read-back).
  virtual CameraGradient ReadCameraGradient() const = 0;
  std::array<float, 16> ReadViewMatrixGradient() const { return ReadCameraGradient().viewmat; }
  virtual void ReadOptimizerState(OptimizerState* state) const = 0;
  // The track points (refined by TrackPointAdamStep) and their Adam state.
  virtual void ReadTrackPointState(TrackPointState* state) const = 0;
  // Restores points, moments and step counter (same P as SetTrackPoints).
  virtual void WriteTrackPointState(const TrackPointState& state) = 0;
  // Restores moments and step counters (Count() must equal state.m.Size()).
  virtual void WriteOptimizerState(const OptimizerState& state) = 0;
  // Number of non-finite values in the parameters (the NaN/Inf guard).
  virtual int64_t CountNonFinite() const = 0;

  // --- Rendering outside training ---------------------------------------
  // Renders any camera (evaluation, held-out views).
  virtual void Render(const RenderCamera& camera, int sh_degree,
                      const std::array<float, 3>& background, RenderOutput* out) = 0;
  // Back-propagates given image gradients v_rgb [H*W*3] and v_alpha [H*W]
  // (may be null) through Render into the parameter gradients (overwritten)
  // and the view-matrix gradient. For tests (CPU vs CUDA parity, FD checks).
  virtual void RenderBackward(const RenderCamera& camera, int sh_degree,
                              const std::array<float, 3>& background, const float* v_rgb,
                              const float* v_alpha) = 0;

  // Importance guidance: renders `camera` and returns, per Gaussian, the sums
  // over the pixels it colours (those the forward compositing composites) of
  // w * phi_hi, w * phi_lo and w, w = 1 or T * alpha by `attribution`, and its
  // footprint (ViewAccumulation). CPU: gs_trainer/render/cpu/importance.h;
  // CUDA: cuda/raster/rasterize_importance.cu.
  virtual void AccumulateImportance(const RenderCamera& camera, int sh_degree,
                                    const std::array<float, 3>& background, const float* phi_hi,
                                    const float* phi_lo, ImportanceAttribution attribution,
                                    ViewAccumulation* out) = 0;

  // Peak device memory in bytes since Initialize (0 on the CPU).
  virtual int64_t PeakDeviceMemoryBytes() const = 0;
};

// Which backend CreateBackend makes: kAuto (CUDA when built with it and a device
// exists, else the CPU), kCpu or kCuda. Its names (--GsTrain.device) are
// gs_trainer/train/gs_train_options.h's.
enum class BackendDevice { kAuto, kCpu, kCuda };

// Throws salientgs::Error for kCuda when CUDA is unavailable.
std::unique_ptr<Backend> CreateBackend(BackendDevice device);

// The CPU reference (cpu_backend.cc). `double_precision` runs the same math in
// double (finite-difference tests, the fp64 side of CPU-vs-CUDA parity tests);
// the interface still exchanges float.
std::unique_ptr<Backend> CreateCpuBackend(bool double_precision = false);
// The CUDA backend (cuda_backend.cc), compiled only with SALIENTGS_CUDA_ENABLED.
std::unique_ptr<Backend> CreateCudaBackend();

}  // namespace salientgs
