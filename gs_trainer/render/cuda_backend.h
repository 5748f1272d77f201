// The CUDA implementation of the trainer Backend (contract: docs/design/backend.md). All
// Gaussian state, gradients, Adam moments and training images live in device memory at the
// capacity given to Initialize; a training iteration issues kernels on one stream and
// synchronises once (the tile-pair count that sizes the sort). Built only with CUDA.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <cuda_runtime_api.h>

#include "cuda/include/gs_cuda/device_buffer.h"
#include "cuda/include/gs_cuda/loss.h"
#include "cuda/include/gs_cuda/raster_types.h"
#include "cuda/include/gs_cuda/rasterize.h"
#include "cuda/include/gs_cuda/tile_binning.h"
#include "gs_trainer/render/backend.h"

namespace salientgs {

class CudaBackend final : public Backend {
 public:
  CudaBackend();
  ~CudaBackend() override;

  std::string Name() const override;
  void Initialize(const GaussianParams& params, int64_t capacity) override;
  void SetTrainingImages(const std::vector<RenderCamera>& cameras, const std::vector<const float*>& images) override;
  void SetTrainingCamera(int index, const RenderCamera& camera) override;
  void SetTrainingObservations(const std::vector<std::vector<ReprojectionObservation>>& observations) override;
  void SetTrackPoints(const std::vector<float>& xyz) override;
  void TrackPointAdamStep(const TrackPointAdamConfig& cfg) override;
  void ReadTrackPointState(TrackPointState* state) const override;
  void WriteTrackPointState(const TrackPointState& state) override;
  void TrainStep(const TrainStepConfig& cfg) override;
  void AdamStep(const AdamConfig& cfg) override;
  void AddPositionNoise(const NoiseConfig& cfg) override;
  void ApplyPopulationUpdate(const PopulationUpdate& update) override;
  int64_t Count() const override { return count_; }
  int64_t Capacity() const override { return capacity_; }
  StepStats LastStepStats() const override;
  void ReadOpacities(std::vector<float>* opacities) const override;
  void ReadParameters(GaussianParams* params) const override;
  void ReadGradients(GaussianParams* grads) const override;
  CameraGradient ReadCameraGradient() const override;
  void ReadOptimizerState(OptimizerState* state) const override;
  void WriteOptimizerState(const OptimizerState& state) override;
  int64_t CountNonFinite() const override;
  void Render(const RenderCamera& camera, int sh_degree, const std::array<float, 3>& background,
              RenderOutput* out) override;
  void RenderBackward(const RenderCamera& camera, int sh_degree, const std::array<float, 3>& background,
                      const float* v_rgb, const float* v_alpha) override;
  void AccumulateImportance(const RenderCamera& camera, int sh_degree, const std::array<float, 3>& background,
                            const float* phi_hi, const float* phi_lo, ImportanceAttribution attribution,
                            ViewAccumulation* out) override;
  int64_t PeakDeviceMemoryBytes() const override { return peak_bytes_; }

 private:
  // One block of per-Gaussian float arrays (parameters, gradients or a moment), each at capacity.
  struct Blocks {
    cuda::DeviceBuffer<float> means, log_scales, quats, opacity_logits, sh;
    void Allocate(int64_t capacity, int num_coeffs);
    void Zero(int64_t count, int num_coeffs, cudaStream_t stream);
    void Upload(const GaussianParams& p, cudaStream_t stream);
    void Download(int64_t count, int sh_degree, cudaStream_t stream, GaussianParams* out) const;
    size_t Bytes() const;
  };

  cuda::DeviceGaussians DeviceView() const;
  cuda::DeviceGaussianGrads GradView();
  // Projection, SH, binning and compositing of `camera` into the per-pixel buffers.
  void RenderForwardInternal(const RenderCamera& camera, int sh_degree, const std::array<float, 3>& background);
  // Back-propagates v_image_ (and v_alpha, device, may be null) into grads_ and v_camera_.
  cuda::RasterizeInputs RasterizeInputsFor(int width, int height, const std::array<float, 3>& background) const;
  void RenderBackwardInternal(const float* v_alpha_device);
  void EnsurePixelBuffers(int width, int height);
  void UpdatePeakMemory();

  cudaStream_t stream_ = nullptr;
  int sh_degree_ = 3;
  int num_coeffs_ = 16;
  int64_t count_ = 0;
  int64_t capacity_ = 0;
  Blocks params_, grads_, m_, v_;
  std::array<int64_t, kNumParamGroups> steps_ = {0, 0, 0, 0, 0, 0};
  bool grads_valid_ = false;

  // Per-Gaussian screen-space state and its gradients (capacity).
  cuda::DeviceBuffer<int> radii_;
  cuda::DeviceBuffer<float> means2d_, depths_, conics_, opacities_, colors_;
  cuda::DeviceBuffer<float> v_means2d_, v_conics_, v_opacities_, v_colors_;
  cuda::TileBinner binner_;

  // Per-pixel buffers of the current render (grown to the largest image).
  cuda::RasterCamera last_camera_;
  int last_sh_degree_ = 0;
  std::array<float, 3> last_background_ = {0, 0, 0};
  cuda::DeviceBuffer<float> image_, alpha_, final_t_, v_image_, v_alpha_, ssim_partials_;
  cuda::DeviceBuffer<int> last_contributor_;
  cuda::DeviceBuffer<int> num_visible_;   // [1]
  cuda::DeviceBuffer<double> loss_sums_;  // [6]: sum |d|, sum SSIM, sum o, sum s, sum |r|, sum rho(r) of the BA term
  cuda::DeviceBuffer<float> v_camera_;    // [kCameraGradientSize]: view matrix, then fx, fy, cx, cy
  cuda::DeviceBuffer<float> importance_sums_;  // [N, 3], importance passes only (allocated on first use)

  // Training views.
  std::vector<RenderCamera> cameras_;
  std::vector<cuda::DeviceBuffer<float>> images_;
  std::vector<cuda::DeviceBuffer<cuda::ReprojectionObservation>> observations_;  // per training image [M]
  cuda::DeviceBuffer<float> track_points_, track_grad_, track_m_, track_v_;      // [P, 3]
  int64_t track_steps_ = 0;
  int64_t points_observed_ = 0;  // the track points the observations refer to
  std::vector<int> observation_counts_;
  int last_observations_ = 0;

  // What LastStepStats needs to turn the device sums into means.
  TrainStepConfig last_cfg_;
  int64_t last_pixels_ = 0;
  int64_t last_ssim_windows_ = 0;
  int64_t last_count_ = 0;
  int64_t peak_bytes_ = 0;
};

}  // namespace salientgs
