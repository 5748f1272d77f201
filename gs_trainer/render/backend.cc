#include "gs_trainer/render/backend.h"

#include <algorithm>

#include "colmap_ext/util/logging.h"
#include "cuda/include/gs_cuda/device.h"

namespace salientgs {

void GaussianParams::Resize(size_t n) {
  const size_t k = static_cast<size_t>(K());
  means.resize(n * 3, 0.f);
  log_scales.resize(n * 3, 0.f);
  quats.resize(n * 4, 0.f);
  opacity_logits.resize(n, 0.f);
  sh.resize(n * k * 3, 0.f);
}

void ViewAccumulation::Resize(size_t n) {
  sum_phi_hi.assign(n, 0.0);
  sum_phi_lo.assign(n, 0.0);
  sum_weight.assign(n, 0.0);
  footprint.assign(n, 0.0);
}

void GaussianParams::CheckShapes() const {
  const size_t n = Size();
  THROW_CHECK_MSG(sh_degree >= 0 && sh_degree <= 3, "SH degree must be in [0, 3], got " << sh_degree);
  THROW_CHECK_MSG(means.size() == n * 3 && log_scales.size() == n * 3 && quats.size() == n * 4 &&
                      sh.size() == n * static_cast<size_t>(K()) * 3,
                  "Gaussian parameter blocks disagree in size (N = " << n << ")");
}

int64_t CheckObservedPoints(const std::vector<std::vector<ReprojectionObservation>>& observations,
                            int64_t num_points) {
  int64_t needed = 0;
  for (const auto& view : observations)
    for (const ReprojectionObservation& o : view) {
      THROW_CHECK_MSG(o.point >= 0 && o.point < num_points,
                      "observation of track point " << o.point << ", only " << num_points << " were set");
      needed = std::max<int64_t>(needed, o.point + 1);
    }
  return needed;
}

void CheckTrackPointsCoverObservations(int64_t num_points, int64_t points_observed) {
  THROW_CHECK_MSG(num_points >= points_observed, "the observations uploaded refer to " << points_observed
                                                     << " track points, only " << num_points << " are set now");
}

std::unique_ptr<Backend> CreateBackend(BackendDevice device) {
  switch (device) {
    case BackendDevice::kCpu: return CreateCpuBackend(false);
    case BackendDevice::kCuda:
    case BackendDevice::kAuto: {
#ifdef SALIENTGS_CUDA_ENABLED
      if (cuda::DeviceAvailable()) return CreateCudaBackend();
      if (device == BackendDevice::kCuda) {
        THROW_ERROR("--GsTrain.device cuda: no usable CUDA device (" << cuda::DeviceDescription()
                                                                     << "); use --GsTrain.device cpu");
      }
#else
      if (device == BackendDevice::kCuda) {
        THROW_ERROR("--GsTrain.device cuda: this build has no CUDA backend (configure with "
                    "-DSALIENTGS_CUDA=ON); use --GsTrain.device cpu");
      }
#endif
      LOG(INFO) << "No CUDA device available; training on the CPU backend";
      return CreateCpuBackend(false);
    }
  }
  THROW_ERROR("--GsTrain.device: value " << static_cast<int>(device) << " is not one of auto | cpu | cuda");
}

}  // namespace salientgs
