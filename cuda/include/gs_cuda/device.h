// CUDA device discovery and a toolchain self-test, callable without nvcc.
// Without CUDA support compiled in, every function reports "no device".
#pragma once

#include <string>
#include <vector>

namespace salientgs {
namespace cuda {

// True when built with CUDA and at least one device can be used.
bool DeviceAvailable();
// Name and compute capability of device 0, or the reason there is none.
std::string DeviceDescription();
// True when this build contains the CUDA backend.
bool BuiltWithCuda();

// y = a * x + y on the device (the toolchain self-test). Throws salientgs::Error
// when no device is available or a CUDA call fails.
void Saxpy(float a, const std::vector<float>& x, std::vector<float>* y);

}  // namespace cuda
}  // namespace salientgs
