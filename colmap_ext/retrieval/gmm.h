// Diagonal Gaussian mixture (the Fisher-vector vocabulary), trained with
// VLFeat's EM (vl_gmm, k-means initialisation). VLFeat stays inside gmm.cc
// and fisher_vector.cc.
#pragma once

#include <cstdint>
#include <vector>

#include "colmap_ext/retrieval/descriptor_sampling.h"

namespace salientgs {

struct GmmTrainingOptions {
  int num_components = 64;   // M
  int max_iterations = 25;   // EM iterations
  uint64_t seed = 42;        // k-means / EM initialisation
};

class GaussianMixture {
 public:
  // Trains on the rows of `samples`; needs at least num_components rows.
  // Deterministic for a fixed seed: EM runs single-threaded because VLFeat's
  // multi-threaded M-step sums thread partials in a racy order.
  void Train(const DescriptorMatrix& samples, const GmmTrainingOptions& options);
  // Sets the parameters directly (tests); sizes M*D, M*D, M.
  void SetParameters(int num_components, int dims, std::vector<float> means,
                     std::vector<float> variances, std::vector<float> priors);

  int NumComponents() const { return num_components_; }
  int Dims() const { return dims_; }
  // Row-major M x D.
  const std::vector<float>& Means() const { return means_; }
  const std::vector<float>& Variances() const { return variances_; }
  const std::vector<float>& Priors() const { return priors_; }
  double LogLikelihood() const { return log_likelihood_; }

 private:
  int num_components_ = 0;
  int dims_ = 0;
  std::vector<float> means_, variances_, priors_;
  double log_likelihood_ = 0;
};

}  // namespace salientgs
