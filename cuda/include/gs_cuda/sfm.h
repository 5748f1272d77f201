// CUDA twins of the first-order mapper's per-pair reductions over matches
// (colmap_ext/global_sfm/pair_reductions.h is the CPU path and the
// specification; the per-match terms are shared through sfm_math.h).
// Launchers only, compiles without nvcc; without CUDA every call throws.
//
// The matches of P image pairs are uploaded once: unit bearings of every
// keypoint ([K, 3], all images concatenated), the two global keypoint indices
// of each match ([M, 2]) and the CSR offsets of the pairs ([P + 1]). One block
// reduces one pair in double precision; per-pair inputs and outputs are small
// host arrays, per-match masks are uint8 [M].
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

namespace salientgs {
namespace cuda {

class SfmPairReducer {
 public:
  SfmPairReducer(const double* bearings /*[K, 3]*/, size_t num_keypoints, const int* matches /*[M, 2]*/,
                 const int64_t* pair_offsets /*[P + 1]*/, int num_pairs);
  ~SfmPairReducer();
  SfmPairReducer(const SfmPairReducer&) = delete;
  SfmPairReducer& operator=(const SfmPairReducer&) = delete;

  int NumPairs() const;
  size_t NumMatches() const;

  // Epipolar adjustment: per pair the 45 lower entries of W = sum w_k a_k a_k^T
  // over the active matches (a_k = vec(x2 x1^T), w_k = 1 or 1 / (|a_k . f| + epsilon)
  // with f the pair's current normalised vec(F)) and the number of active matches.
  void EpipolarForms(const double* f /*[P, 9]*/, const uint8_t* active /*[M]*/, bool least_squares, double epsilon,
                     double* forms /*[P, 45]*/, int64_t* counts /*[P]*/);
  // Pruning: active[k] = original[k] && |x2^T F x1| < threshold.
  void EpipolarPrune(const double* f /*[P, 9]*/, const uint8_t* original /*[M]*/, double threshold,
                     uint8_t* active /*[M]*/);

  // Relative translations with fixed rotations R (row-major [P, 9]): per pair
  // the 6 lower entries of A = sum w_k m_k m_k^T over the matches with fit[k]
  // and |m_k| >= min_sin (m_k = R x1 x x2; w_k = 1 when unweighted, else
  // 1 / (|t . m_k| + epsilon)).
  void TranslationForms(const double* R /*[P, 9]*/, const double* t /*[P, 3]*/, const uint8_t* fit /*[M]*/,
                        double min_sin, bool unweighted, double epsilon, double* forms /*[P, 6]*/);
  // Sign vote: among active matches with |m| >= min_sin and |t . m| < max_error,
  // how many are cheiral under +t and under -t.
  void TranslationSigns(const double* R /*[P, 9]*/, const double* t /*[P, 3]*/, const uint8_t* active /*[M]*/,
                        double min_sin, double max_error, int* positive /*[P]*/, int* negative /*[P]*/);
  // Inlier masks and support: for each active match low = |t . m| < max_error,
  // small = |m| < min_sin; active = low && (cheiral || small) (in place), and
  // support[p] counts low && !small && cheiral.
  void TranslationSupport(const double* R /*[P, 9]*/, const double* t /*[P, 3]*/, double min_sin, double max_error,
                          uint8_t* active /*[M], in/out*/, int* support /*[P]*/);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cuda
}  // namespace salientgs
