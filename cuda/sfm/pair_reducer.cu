// SPDX-License-Identifier: BSD-3-Clause
// SfmPairReducer: uploads the matches once; the reductions live in
// epipolar_forms.cu and translation_forms.cu.
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/include/gs_cuda/device.h"
#include "cuda/sfm/pair_reducer.cuh"

namespace salientgs {
namespace cuda {

SfmPairReducer::SfmPairReducer(const double* bearings, size_t num_keypoints, const int* matches,
                               const int64_t* pair_offsets, int num_pairs)
    : impl_(std::make_unique<Impl>()) {
  if (!DeviceAvailable()) THROW_ERROR("SfmPairReducer: " << DeviceDescription());
  THROW_CHECK_GE(num_pairs, 0);
  impl_->num_pairs = num_pairs;
  impl_->num_matches = static_cast<size_t>(pair_offsets[num_pairs]);
  impl_->bearings.CopyFromHost(bearings, 3 * num_keypoints, impl_->stream);
  impl_->matches.CopyFromHost(matches, 2 * impl_->num_matches, impl_->stream);
  impl_->offsets.CopyFromHost(pair_offsets, static_cast<size_t>(num_pairs) + 1, impl_->stream);
}

SfmPairReducer::~SfmPairReducer() = default;

int SfmPairReducer::NumPairs() const { return impl_->num_pairs; }
size_t SfmPairReducer::NumMatches() const { return impl_->num_matches; }

}  // namespace cuda
}  // namespace salientgs
