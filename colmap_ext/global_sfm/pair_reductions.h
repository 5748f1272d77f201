// The per-pair reductions over matches of stage 6 (relative translations) and
// stage 8 (epipolar adjustment): the only loops whose cost grows with the
// number of matches (millions on large scenes). The matches are
// gathered once into flat arrays; the CPU path (OpenMP over pairs) is the
// specification, and with a CUDA build and a GPU the same reductions run in
// cuda/sfm (gs_cuda/sfm.h). Both share the per-match terms of gs_cuda/sfm_math.h.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/global_sfm/sfm_device.h"
#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

namespace cuda {
class SfmPairReducer;
}

// Whether the reductions run on CUDA: resolves kAuto (CUDA when built with it and
// a GPU is present); throws salientgs::Error for kCuda without a usable GPU.
bool UseCudaForSfm(SfmDevice device);

// The matches of a list of pairs: global keypoint indices into the flat
// bearings (image offsets), CSR over the pairs.
struct PairMatchSet {
  std::vector<double> bearings;    // [K, 3]
  std::vector<int> matches;        // [M, 2]
  std::vector<int64_t> offsets{0}; // [P + 1]
  int NumPairs() const { return static_cast<int>(offsets.size()) - 1; }
  size_t NumMatches() const { return static_cast<size_t>(offsets.back()); }
};

PairMatchSet GatherPairMatches(const std::vector<std::vector<Eigen::Vector3d>>& bearings, const ViewGraph& graph,
                               const std::vector<int>& pairs);

// Dispatches each reduction to the CPU or, when constructed with use_cuda, to
// the device (the matches are uploaded once, in the constructor). Semantics:
// see gs_cuda/sfm.h.
class PairReducer {
 public:
  PairReducer(const PairMatchSet& set, bool use_cuda);
  ~PairReducer();
  bool UsesCuda() const { return device_ != nullptr; }

  void EpipolarForms(const std::vector<double>& f, const std::vector<uint8_t>& active, bool least_squares,
                     double epsilon, std::vector<double>* forms, std::vector<int64_t>* counts) const;
  void EpipolarPrune(const std::vector<double>& f, const std::vector<uint8_t>& original, double threshold,
                     std::vector<uint8_t>* active) const;
  void TranslationForms(const std::vector<double>& R, const std::vector<double>& t, const std::vector<uint8_t>& fit,
                        double min_sin, bool unweighted, double epsilon, std::vector<double>* forms) const;
  void TranslationSigns(const std::vector<double>& R, const std::vector<double>& t, const std::vector<uint8_t>& active,
                        double min_sin, double max_error, std::vector<int>* positive, std::vector<int>* negative) const;
  void TranslationSupport(const std::vector<double>& R, const std::vector<double>& t, double min_sin,
                          double max_error, std::vector<uint8_t>* active, std::vector<int>* support) const;
  // Stage 6 in one call: IRLS on the fit matches (num_irls_iterations + 1
  // TranslationForms, the first unweighted, each followed by the smallest
  // eigenvector), the sign vote (TranslationSigns) and the support
  // (TranslationSupport, narrowing active). The CPU path does it all in one
  // pass per pair over cached per-match terms (the separate reductions re-read
  // the matches 12 times); on the device it chains the reductions above.
  void EstimateTranslations(const std::vector<double>& R, const std::vector<uint8_t>& fit, int num_irls_iterations,
                            double min_sin, double irls_epsilon, double max_error, std::vector<uint8_t>* active,
                            std::vector<double>* t, std::vector<int>* support) const;

 private:
  const PairMatchSet& set_;
  std::unique_ptr<cuda::SfmPairReducer> device_;
};

// The symmetric matrix of a form's lower entries (sfm_math::LowerIndex order).
template <int N>
Eigen::Matrix<double, N, N> FormToMatrix(const double* lower) {
  Eigen::Matrix<double, N, N> W;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j <= i; ++j) W(i, j) = W(j, i) = lower[i * (i + 1) / 2 + j];
  }
  return W;
}

}  // namespace salientgs
