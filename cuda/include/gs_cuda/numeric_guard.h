// SPDX-License-Identifier: BSD-3-Clause
// The trainer's NaN/Inf guard on device memory. Launcher only; compiles without nvcc.
#pragma once

#include <cuda_runtime_api.h>

#include <cstdint>

namespace salientgs {
namespace cuda {

// *count += number of non-finite values among data[0..n).
void CountNonFinite(int64_t n, const float* data /*[n]*/, unsigned long long* count /*[1]*/, cudaStream_t stream);

}  // namespace cuda
}  // namespace salientgs
