// SPDX-License-Identifier: BSD-3-Clause
// CUDA error checks that throw salientgs::Error with file and line (never abort). Compiles without
// nvcc (the runtime API header only), so the nvcc-free public headers may use it.
#pragma once

#include <cuda_runtime_api.h>

#include <sstream>
#include <stdexcept>

#include "colmap_ext/util/logging.h"

#define CUDA_CHECK(call)                                                                  \
  do {                                                                                    \
    const cudaError_t salientgs_err_ = (call);                                            \
    if (salientgs_err_ != cudaSuccess) {                                                  \
      THROW_ERROR("CUDA error " << cudaGetErrorName(salientgs_err_) << " ("               \
                                << cudaGetErrorString(salientgs_err_) << ") at "           \
                                << ::salientgs::internal::Basename(__FILE__) << ":" << __LINE__); \
    }                                                                                     \
  } while (0)

// After every kernel launch.
#define CUDA_CHECK_LAUNCH() CUDA_CHECK(cudaGetLastError())
