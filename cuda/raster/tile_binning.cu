// SPDX-License-Identifier: BSD-3-Clause
// Tile binning: rectangles, scan, keys, CUB radix sort, ranges (design doc section 3).
#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_scan.cuh>

#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/raster_config.h"
#include "cuda/include/gs_cuda/tile_binning.h"

namespace salientgs {
namespace cuda {
namespace {

// Exclusive-end tile rectangle of a Gaussian (DGR's getRect with floor instead of int truncation).
__device__ __forceinline__ void TileRect(float u, float v, int rx, int ry, int grid_x, int grid_y, int* x0, int* y0,
                                         int* x1, int* y1) {
  *x0 = min(grid_x, max(0, static_cast<int>(floorf((u - rx) / kTileSize))));
  *x1 = min(grid_x, max(0, static_cast<int>(floorf((u + rx + kTileSize - 1) / kTileSize))));
  *y0 = min(grid_y, max(0, static_cast<int>(floorf((v - ry) / kTileSize))));
  *y1 = min(grid_y, max(0, static_cast<int>(floorf((v + ry + kTileSize - 1) / kTileSize))));
}

__global__ void CountTilesKernel(int n, int grid_x, int grid_y,
                                 const int* __restrict__ radii,      // [N, 2]
                                 const float* __restrict__ means2d,  // [N, 2]
                                 int32_t* __restrict__ counts) {     // [N]
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  const int rx = radii[2 * i], ry = radii[2 * i + 1];
  if (rx <= 0 || ry <= 0) {
    counts[i] = 0;
    return;
  }
  int x0, y0, x1, y1;
  TileRect(means2d[2 * i], means2d[2 * i + 1], rx, ry, grid_x, grid_y, &x0, &y0, &x1, &y1);
  counts[i] = (x1 - x0) * (y1 - y0);
}

__global__ void EmitKeysKernel(int n, int grid_x, int grid_y,
                               const int* __restrict__ radii,            // [N, 2]
                               const float* __restrict__ means2d,        // [N, 2]
                               const float* __restrict__ depths,         // [N]
                               const int64_t* __restrict__ offsets,      // [N] inclusive
                               uint64_t* __restrict__ keys,              // [P]
                               int32_t* __restrict__ values) {           // [P]
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  const int rx = radii[2 * i], ry = radii[2 * i + 1];
  if (rx <= 0 || ry <= 0) return;
  int x0, y0, x1, y1;
  TileRect(means2d[2 * i], means2d[2 * i + 1], rx, ry, grid_x, grid_y, &x0, &y0, &x1, &y1);
  int64_t out = offsets[i] - static_cast<int64_t>(x1 - x0) * (y1 - y0);
  // Positive floats sort like their bit patterns (z >= near > 0).
  const uint64_t depth_bits = __float_as_uint(depths[i]);
  for (int ty = y0; ty < y1; ++ty) {
    for (int tx = x0; tx < x1; ++tx) {
      keys[out] = (static_cast<uint64_t>(ty * grid_x + tx) << 32) | depth_bits;
      values[out] = i;
      ++out;
    }
  }
}

__global__ void TileRangesKernel(int64_t num_pairs, const uint64_t* __restrict__ keys,  // [P] sorted
                                 int32_t* __restrict__ ranges) {                      // [T, 2]
  const int64_t idx = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (idx >= num_pairs) return;
  const int tile = static_cast<int>(keys[idx] >> 32);
  if (idx == 0) {
    ranges[2 * tile] = 0;
  } else {
    const int prev = static_cast<int>(keys[idx - 1] >> 32);
    if (prev != tile) {
      ranges[2 * prev + 1] = static_cast<int32_t>(idx);
      ranges[2 * tile] = static_cast<int32_t>(idx);
    }
  }
  if (idx == num_pairs - 1) ranges[2 * tile + 1] = static_cast<int32_t>(num_pairs);
}

int BitsFor(int value) {
  int bits = 0;
  while ((1ll << bits) <= value) ++bits;
  return bits;
}

}  // namespace

int64_t TileBinner::Bin(int n, const int* radii, const float* means2d, const float* depths, int width, int height,
                        cudaStream_t stream) {
  grid_x_ = CeilDiv(width, kTileSize);
  grid_y_ = CeilDiv(height, kTileSize);
  const int num_tiles = grid_x_ * grid_y_;
  tile_ranges_.Resize(2 * static_cast<size_t>(num_tiles));
  tile_ranges_.ZeroAsync(stream);
  num_pairs_ = 0;
  if (n == 0) return 0;

  constexpr int kBlock = 256;
  tile_counts_.Resize(n);
  tile_offsets_.Resize(n);
  CountTilesKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(n, grid_x_, grid_y_, radii, means2d,
                                                               tile_counts_.data());
  CUDA_CHECK_LAUNCH();
  size_t scratch_bytes = 0;
  CUDA_CHECK(cub::DeviceScan::InclusiveSum(nullptr, scratch_bytes, tile_counts_.data(), tile_offsets_.data(), n,
                                           stream));
  cub_scratch_.Resize(scratch_bytes);
  CUDA_CHECK(cub::DeviceScan::InclusiveSum(cub_scratch_.data(), scratch_bytes, tile_counts_.data(),
                                           tile_offsets_.data(), n, stream));
  CUDA_CHECK(cudaMemcpyAsync(&num_pairs_, tile_offsets_.data() + (n - 1), sizeof(int64_t), cudaMemcpyDeviceToHost,
                             stream));
  CUDA_CHECK(cudaStreamSynchronize(stream));
  THROW_CHECK_MSG(num_pairs_ < (1ll << 31), "tile binning: " << num_pairs_
                                                             << " Gaussian-tile pairs exceed the 2^31 sort limit");
  if (num_pairs_ == 0) return 0;

  const size_t p = static_cast<size_t>(num_pairs_);
  keys_.Resize(p);
  keys_sorted_.Resize(p);
  values_.Resize(p);
  values_sorted_.Resize(p);
  EmitKeysKernel<<<CeilDiv(n, kBlock), kBlock, 0, stream>>>(n, grid_x_, grid_y_, radii, means2d, depths,
                                                             tile_offsets_.data(), keys_.data(), values_.data());
  CUDA_CHECK_LAUNCH();
  // Sort only the bits in use: 32 depth bits plus enough for the tile id (DGR).
  const int end_bit = 32 + BitsFor(num_tiles);
  CUDA_CHECK(cub::DeviceRadixSort::SortPairs(nullptr, scratch_bytes, keys_.data(), keys_sorted_.data(),
                                             values_.data(), values_sorted_.data(), static_cast<int>(p), 0, end_bit,
                                             stream));
  cub_scratch_.Resize(scratch_bytes);
  CUDA_CHECK(cub::DeviceRadixSort::SortPairs(cub_scratch_.data(), scratch_bytes, keys_.data(), keys_sorted_.data(),
                                             values_.data(), values_sorted_.data(), static_cast<int>(p), 0, end_bit,
                                             stream));
  TileRangesKernel<<<CeilDiv(num_pairs_, kBlock), kBlock, 0, stream>>>(num_pairs_, keys_sorted_.data(),
                                                                        tile_ranges_.data());
  CUDA_CHECK_LAUNCH();
  return num_pairs_;
}

size_t TileBinner::AllocatedBytes() const {
  return tile_counts_.capacity() * 4 + tile_offsets_.capacity() * 8 + (keys_.capacity() + keys_sorted_.capacity()) * 8 +
         (values_.capacity() + values_sorted_.capacity()) * 4 + tile_ranges_.capacity() * 4 + cub_scratch_.capacity();
}

}  // namespace cuda
}  // namespace salientgs
