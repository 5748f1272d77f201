// Exact SIFT descriptor matching with COLMAP 3.8's criteria: integer dot
// products of the uint8 descriptors, the two nearest neighbours per
// descriptor, angular distance acos(dot / 512^2), the max_distance and ratio
// tests, the mutual cross check (COLMAP's MatchSiftFeaturesCPUBruteForce,
// which 3.8 keeps for guided matching).
// COLMAP 3.8's default CPU matcher finds the two neighbours approximately
// (FLANN kd-trees, MatchSiftFeaturesCPUFLANN); on real SIFT the matches agree
// to ~96 % (tests/integration). Ours is exact and still ~10x faster: a blocked
// int16 multiply-add kernel whose dot products are scanned tile by tile while
// in L1 (AVX2 when the CPU has it, a portable loop otherwise), no N1 x N2
// distance matrix in memory.
#pragma once

#include <cstdint>
#include <vector>

#include "colmap_ext/io/features.h"
#include "colmap_ext/matching/sift_matching_options.h"

namespace salientgs {

// Descriptors prepared once per image for MatchSiftDescriptors: int16 rows of
// 128 values, padded to the kernel's block size with zero rows.
class MatchingDescriptors {
 public:
  MatchingDescriptors() = default;
  // Throws salientgs::Error unless the descriptors are 128 wide (SIFT).
  explicit MatchingDescriptors(const FeatureDescriptors& descriptors);
  int NumRows() const { return num_rows_; }
  int NumPaddedRows() const { return num_padded_rows_; }
  const int16_t* Row(int i) const { return values_.data() + static_cast<size_t>(i) * kDims; }
  size_t NumBytes() const { return values_.size() * sizeof(int16_t); }
  static constexpr int kDims = 128;
  static constexpr int kRowBlock = 4;    // rows of image 1 per kernel call
  static constexpr int kRowPadding = 8;  // rows are padded to a multiple of this

 private:
  int num_rows_ = 0;
  int num_padded_rows_ = 0;
  std::vector<int16_t> values_;  // [num_padded_rows_, 128]
};

enum class MatchingKernel { kAuto, kPortable };

// Whether kAuto runs the AVX2 kernel on this CPU.
bool MatchingKernelUsesAvx2();

// Matches of descriptors1 -> descriptors2 in increasing point2D_idx1, as
// COLMAP's brute-force matcher returns them.
FeatureMatches MatchSiftDescriptors(const MatchingDescriptors& descriptors1, const MatchingDescriptors& descriptors2,
                                    const SiftMatchingOptions& options, MatchingKernel kernel = MatchingKernel::kAuto);

}  // namespace salientgs
