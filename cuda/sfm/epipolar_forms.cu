// SPDX-License-Identifier: BSD-3-Clause
// Epipolar adjustment's per-pair reductions (first_order_sfm.md section 9):
// the IRLS-weighted 9x9 forms W = sum w a a^T and the pruning masks. One block
// per pair; double precision as the CPU twin (colmap_ext/global_sfm/pair_reductions.cc).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/include/gs_cuda/sfm_math.h"
#include "cuda/sfm/block_sum.cuh"
#include "cuda/sfm/pair_reducer.cuh"

namespace salientgs {
namespace cuda {
namespace {

using namespace sfm_math;  // NOLINT: the per-match terms shared with the CPU path

constexpr int kFormValues = kNumEpipolarFormEntries + 1;  // + the active count

__global__ void EpipolarFormsKernel(const double* __restrict__ bearings,  // [K, 3]
                                    const int* __restrict__ matches,      // [M, 2]
                                    const int64_t* __restrict__ offsets,  // [P + 1]
                                    const double* __restrict__ f,         // [P, 9]
                                    const uint8_t* __restrict__ active,   // [M]
                                    bool least_squares, double epsilon,
                                    double* __restrict__ sums) {          // [P, 46]
  const int p = blockIdx.x;
  double fp[9];
#pragma unroll
  for (int k = 0; k < 9; ++k) fp[k] = f[9 * p + k];
  double acc[kFormValues];
#pragma unroll
  for (int k = 0; k < kFormValues; ++k) acc[k] = 0;
  for (int64_t k = offsets[p] + threadIdx.x; k < offsets[p + 1]; k += kSfmBlock) {
    if (!active[k]) continue;
    double a[9];
    EpipolarRow(bearings + 3 * matches[2 * k], bearings + 3 * matches[2 * k + 1], a);
    const double w = least_squares ? 1.0 : IrlsWeight(Dot9(a, fp), epsilon);
#pragma unroll
    for (int i = 0; i < 9; ++i) {
      const double wa = w * a[i];
#pragma unroll
      for (int j = 0; j <= i; ++j) acc[LowerIndex(i, j)] += wa * a[j];
    }
    acc[kNumEpipolarFormEntries] += 1;
  }
  BlockSumToGlobal<kFormValues, kSfmBlock>(acc, sums + static_cast<size_t>(kFormValues) * p);
}

__global__ void EpipolarPruneKernel(const double* __restrict__ bearings, const int* __restrict__ matches,
                                    const int64_t* __restrict__ offsets, const double* __restrict__ f,  // [P, 9]
                                    const uint8_t* __restrict__ original,                            // [M]
                                    double threshold, uint8_t* __restrict__ active) {                // [M]
  const int p = blockIdx.x;
  double fp[9];
#pragma unroll
  for (int k = 0; k < 9; ++k) fp[k] = f[9 * p + k];
  for (int64_t k = offsets[p] + threadIdx.x; k < offsets[p + 1]; k += kSfmBlock) {
    double a[9];
    EpipolarRow(bearings + 3 * matches[2 * k], bearings + 3 * matches[2 * k + 1], a);
    active[k] = original[k] && fabs(Dot9(a, fp)) < threshold;
  }
}

}  // namespace

void SfmPairReducer::EpipolarForms(const double* f, const uint8_t* active, bool least_squares, double epsilon,
                                   double* forms, int64_t* counts) {
  Impl& d = *impl_;
  if (d.num_pairs == 0) return;
  d.pair_matrix.CopyFromHost(f, 9 * static_cast<size_t>(d.num_pairs), d.stream);
  d.mask.CopyFromHost(active, d.num_matches, d.stream);
  d.sums.Resize(static_cast<size_t>(kFormValues) * d.num_pairs);
  EpipolarFormsKernel<<<d.num_pairs, kSfmBlock, 0, d.stream>>>(d.bearings.data(), d.matches.data(), d.offsets.data(),
                                                               d.pair_matrix.data(), d.mask.data(), least_squares,
                                                               epsilon, d.sums.data());
  CUDA_CHECK_LAUNCH();
  const std::vector<double> sums = d.sums.ToHost(d.stream);
  for (int p = 0; p < d.num_pairs; ++p) {
    const double* s = sums.data() + static_cast<size_t>(kFormValues) * p;
    std::copy(s, s + kNumEpipolarFormEntries, forms + static_cast<size_t>(kNumEpipolarFormEntries) * p);
    counts[p] = static_cast<int64_t>(s[kNumEpipolarFormEntries]);
  }
}

void SfmPairReducer::EpipolarPrune(const double* f, const uint8_t* original, double threshold, uint8_t* active) {
  Impl& d = *impl_;
  if (d.num_pairs == 0) return;
  d.pair_matrix.CopyFromHost(f, 9 * static_cast<size_t>(d.num_pairs), d.stream);
  d.mask.CopyFromHost(original, d.num_matches, d.stream);
  d.mask_out.Resize(d.num_matches);
  EpipolarPruneKernel<<<d.num_pairs, kSfmBlock, 0, d.stream>>>(d.bearings.data(), d.matches.data(), d.offsets.data(),
                                                               d.pair_matrix.data(), d.mask.data(), threshold,
                                                               d.mask_out.data());
  CUDA_CHECK_LAUNCH();
  d.mask_out.CopyToHost(active, d.num_matches, d.stream);
}

}  // namespace cuda
}  // namespace salientgs
