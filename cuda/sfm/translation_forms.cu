// SPDX-License-Identifier: BSD-3-Clause
// Relative translations' per-pair reductions with fixed rotations
// (first_order_sfm.md section 7): the IRLS 3x3 forms sum w m m^T, the
// cheirality sign vote and the inlier masks with their support. One block per
// pair; double precision as the CPU twin (colmap_ext/global_sfm/pair_reductions.cc).
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/include/gs_cuda/sfm_math.h"
#include "cuda/sfm/block_sum.cuh"
#include "cuda/sfm/pair_reducer.cuh"

namespace salientgs {
namespace cuda {
namespace {

using namespace sfm_math;  // NOLINT: the per-match terms shared with the CPU path

__device__ __forceinline__ void LoadPair(const double* __restrict__ R, const double* __restrict__ t, int p,
                                         double* Rp, double* tp) {
#pragma unroll
  for (int k = 0; k < 9; ++k) Rp[k] = R[9 * p + k];
#pragma unroll
  for (int k = 0; k < 3; ++k) tp[k] = t[3 * p + k];
}

__global__ void TranslationFormsKernel(const double* __restrict__ bearings, const int* __restrict__ matches,
                                       const int64_t* __restrict__ offsets,
                                       const double* __restrict__ R,      // [P, 9]
                                       const double* __restrict__ t,      // [P, 3]
                                       const uint8_t* __restrict__ fit,   // [M]
                                       double min_sin, bool unweighted, double epsilon,
                                       double* __restrict__ sums) {       // [P, 6]
  const int p = blockIdx.x;
  double Rp[9], tp[3];
  LoadPair(R, t, p, Rp, tp);
  double acc[kNumTranslationFormEntries];
#pragma unroll
  for (int k = 0; k < kNumTranslationFormEntries; ++k) acc[k] = 0;
  for (int64_t k = offsets[p] + threadIdx.x; k < offsets[p + 1]; k += kSfmBlock) {
    if (!fit[k]) continue;
    double r1[3], m[3];
    TranslationRow(Rp, bearings + 3 * matches[2 * k], bearings + 3 * matches[2 * k + 1], r1, m);
    if (sqrt(Dot3(m, m)) < min_sin) continue;
    const double w = unweighted ? 1.0 : IrlsWeight(Dot3(tp, m), epsilon);
#pragma unroll
    for (int i = 0; i < 3; ++i) {
#pragma unroll
      for (int j = 0; j <= i; ++j) acc[LowerIndex(i, j)] += w * m[i] * m[j];
    }
  }
  BlockSumToGlobal<kNumTranslationFormEntries, kSfmBlock>(acc, sums + kNumTranslationFormEntries * static_cast<size_t>(p));
}

__global__ void TranslationSignsKernel(const double* __restrict__ bearings, const int* __restrict__ matches,
                                       const int64_t* __restrict__ offsets, const double* __restrict__ R,
                                       const double* __restrict__ t, const uint8_t* __restrict__ active,
                                       double min_sin, double max_error, double* __restrict__ sums) {  // [P, 2]
  const int p = blockIdx.x;
  double Rp[9], tp[3];
  LoadPair(R, t, p, Rp, tp);
  const double tn[3] = {-tp[0], -tp[1], -tp[2]};
  double acc[2] = {0, 0};
  for (int64_t k = offsets[p] + threadIdx.x; k < offsets[p + 1]; k += kSfmBlock) {
    if (!active[k]) continue;
    const double* x2 = bearings + 3 * matches[2 * k + 1];
    double r1[3], m[3];
    TranslationRow(Rp, bearings + 3 * matches[2 * k], x2, r1, m);
    if (sqrt(Dot3(m, m)) < min_sin || fabs(Dot3(tp, m)) >= max_error) continue;
    acc[0] += RaysCheiral(r1, x2, tp) ? 1 : 0;
    acc[1] += RaysCheiral(r1, x2, tn) ? 1 : 0;
  }
  BlockSumToGlobal<2, kSfmBlock>(acc, sums + 2 * static_cast<size_t>(p));
}

__global__ void TranslationSupportKernel(const double* __restrict__ bearings, const int* __restrict__ matches,
                                         const int64_t* __restrict__ offsets, const double* __restrict__ R,
                                         const double* __restrict__ t, double min_sin, double max_error,
                                         uint8_t* __restrict__ active,   // [M], in place
                                         double* __restrict__ sums) {    // [P]
  const int p = blockIdx.x;
  double Rp[9], tp[3];
  LoadPair(R, t, p, Rp, tp);
  double acc[1] = {0};
  for (int64_t k = offsets[p] + threadIdx.x; k < offsets[p + 1]; k += kSfmBlock) {
    if (!active[k]) continue;
    const double* x2 = bearings + 3 * matches[2 * k + 1];
    double r1[3], m[3];
    TranslationRow(Rp, bearings + 3 * matches[2 * k], x2, r1, m);
    const bool low = fabs(Dot3(tp, m)) < max_error;
    const bool small = sqrt(Dot3(m, m)) < min_sin;
    const bool cheiral = RaysCheiral(r1, x2, tp);
    active[k] = low && (cheiral || small);
    acc[0] += (low && !small && cheiral) ? 1 : 0;
  }
  BlockSumToGlobal<1, kSfmBlock>(acc, sums + p);
}

}  // namespace

void SfmPairReducer::TranslationForms(const double* R, const double* t, const uint8_t* fit, double min_sin,
                                      bool unweighted, double epsilon, double* forms) {
  Impl& d = *impl_;
  if (d.num_pairs == 0) return;
  d.UploadPairs(R, t);
  d.mask.CopyFromHost(fit, d.num_matches, d.stream);
  d.sums.Resize(kNumTranslationFormEntries * static_cast<size_t>(d.num_pairs));
  TranslationFormsKernel<<<d.num_pairs, kSfmBlock, 0, d.stream>>>(d.bearings.data(), d.matches.data(), d.offsets.data(),
                                                                  d.pair_matrix.data(), d.pair_vector.data(),
                                                                  d.mask.data(), min_sin, unweighted, epsilon,
                                                                  d.sums.data());
  CUDA_CHECK_LAUNCH();
  d.sums.CopyToHost(forms, kNumTranslationFormEntries * static_cast<size_t>(d.num_pairs), d.stream);
}

void SfmPairReducer::TranslationSigns(const double* R, const double* t, const uint8_t* active, double min_sin,
                                      double max_error, int* positive, int* negative) {
  Impl& d = *impl_;
  if (d.num_pairs == 0) return;
  d.UploadPairs(R, t);
  d.mask.CopyFromHost(active, d.num_matches, d.stream);
  d.sums.Resize(2 * static_cast<size_t>(d.num_pairs));
  TranslationSignsKernel<<<d.num_pairs, kSfmBlock, 0, d.stream>>>(d.bearings.data(), d.matches.data(), d.offsets.data(),
                                                                  d.pair_matrix.data(), d.pair_vector.data(),
                                                                  d.mask.data(), min_sin, max_error, d.sums.data());
  CUDA_CHECK_LAUNCH();
  const std::vector<double> sums = d.sums.ToHost(d.stream);
  for (int p = 0; p < d.num_pairs; ++p) {
    positive[p] = static_cast<int>(sums[2 * p]);
    negative[p] = static_cast<int>(sums[2 * p + 1]);
  }
}

void SfmPairReducer::TranslationSupport(const double* R, const double* t, double min_sin, double max_error,
                                        uint8_t* active, int* support) {
  Impl& d = *impl_;
  if (d.num_pairs == 0) return;
  d.UploadPairs(R, t);
  d.mask.CopyFromHost(active, d.num_matches, d.stream);
  d.sums.Resize(static_cast<size_t>(d.num_pairs));
  TranslationSupportKernel<<<d.num_pairs, kSfmBlock, 0, d.stream>>>(d.bearings.data(), d.matches.data(),
                                                                    d.offsets.data(), d.pair_matrix.data(),
                                                                    d.pair_vector.data(), min_sin, max_error,
                                                                    d.mask.data(), d.sums.data());
  CUDA_CHECK_LAUNCH();
  d.mask.CopyToHost(active, d.num_matches, d.stream);
  const std::vector<double> sums = d.sums.ToHost(d.stream);
  for (int p = 0; p < d.num_pairs; ++p) support[p] = static_cast<int>(sums[p]);
}

}  // namespace cuda
}  // namespace salientgs
