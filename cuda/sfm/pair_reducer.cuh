// SPDX-License-Identifier: BSD-3-Clause
// Device state of SfmPairReducer (gs_cuda/sfm.h), shared by its kernel files.
#pragma once

#include "cuda/include/gs_cuda/device_buffer.h"
#include "cuda/include/gs_cuda/sfm.h"

namespace salientgs {
namespace cuda {

struct SfmPairReducer::Impl {
  int num_pairs = 0;
  size_t num_matches = 0;
  DeviceBuffer<double> bearings;   // [K, 3]
  DeviceBuffer<int> matches;       // [M, 2]
  DeviceBuffer<int64_t> offsets;   // [P + 1]
  // Per-call scratch (kept between calls, so repeated calls stop allocating).
  DeviceBuffer<double> pair_matrix;  // [P, 9]: f or R
  DeviceBuffer<double> pair_vector;  // [P, 3]: t
  DeviceBuffer<uint8_t> mask;        // [M]
  DeviceBuffer<uint8_t> mask_out;    // [M]
  DeviceBuffer<double> sums;         // [P, values per pair]
  cudaStream_t stream = nullptr;     // the default stream: every call is synchronous anyway

  void UploadPairs(const double* R, const double* t) {
    pair_matrix.CopyFromHost(R, 9 * static_cast<size_t>(num_pairs), stream);
    pair_vector.CopyFromHost(t, 3 * static_cast<size_t>(num_pairs), stream);
  }
};

constexpr int kSfmBlock = 128;

}  // namespace cuda
}  // namespace salientgs
