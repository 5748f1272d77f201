// Built when CUDA is off: the same API reporting that no device exists.
#include "cuda/include/gs_cuda/device.h"

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace cuda {

bool BuiltWithCuda() { return false; }
bool DeviceAvailable() { return false; }
std::string DeviceDescription() { return "built without CUDA"; }
void Saxpy(float, const std::vector<float>&, std::vector<float>*) {
  THROW_ERROR("Saxpy: this build has no CUDA support (configure with nvcc present or -DSALIENTGS_CUDA=ON)");
}

}  // namespace cuda
}  // namespace salientgs
