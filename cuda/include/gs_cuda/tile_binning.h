// SPDX-License-Identifier: BSD-3-Clause
// Tile binning (design doc section 3): per-Gaussian tile rectangles, an inclusive scan of the
// counts, one 64-bit key (tile << 32 | depth bits) per (Gaussian, tile) pair, a CUB radix sort
// and the per-tile ranges of the sorted list. Compiles without nvcc.
#pragma once

#include <cuda_runtime_api.h>

#include <cstdint>

#include "cuda/include/gs_cuda/device_buffer.h"

namespace salientgs {
namespace cuda {

// Owns the scratch of the binning; buffers only grow, so steady-state iterations never allocate.
class TileBinner {
 public:
  // Bins the Gaussians with radii > 0. Synchronises once (the pair count sizes the sort).
  // Returns the number of (Gaussian, tile) pairs.
  int64_t Bin(int num_gaussians, const int* radii /*[N, 2]*/, const float* means2d /*[N, 2]*/,
              const float* depths /*[N]*/, int width, int height, cudaStream_t stream);

  int grid_x() const { return grid_x_; }
  int grid_y() const { return grid_y_; }
  int64_t num_pairs() const { return num_pairs_; }
  // [grid_y * grid_x, 2]: [start, end) of each tile in gaussian_ids(); empty tiles are [0, 0).
  const int* tile_ranges() const { return tile_ranges_.data(); }
  // [num_pairs]: Gaussian index per sorted pair (tile-major, front to back within a tile).
  const int* gaussian_ids() const { return values_sorted_.data(); }
  // [num_pairs] sorted keys (tests compare them with the CPU binning).
  const uint64_t* sorted_keys() const { return keys_sorted_.data(); }
  // Bytes currently held (for the memory report).
  size_t AllocatedBytes() const;

 private:
  int grid_x_ = 0;
  int grid_y_ = 0;
  int64_t num_pairs_ = 0;
  DeviceBuffer<int32_t> tile_counts_;   // [N]
  DeviceBuffer<int64_t> tile_offsets_;  // [N] inclusive scan of the counts
  DeviceBuffer<uint64_t> keys_;
  DeviceBuffer<uint64_t> keys_sorted_;
  DeviceBuffer<int32_t> values_;
  DeviceBuffer<int32_t> values_sorted_;
  DeviceBuffer<int32_t> tile_ranges_;
  DeviceBuffer<char> cub_scratch_;
};

}  // namespace cuda
}  // namespace salientgs
