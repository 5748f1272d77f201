// Principal component projection of descriptors (mean-centred, no whitening):
// decorrelating RootSIFT before a diagonal GMM is the usual Fisher-vector
// recipe (Perronnin et al. 2010, "Improving the Fisher kernel...").
#pragma once

#include <Eigen/Core>

#include "colmap_ext/retrieval/descriptor_sampling.h"

namespace salientgs {

class PcaProjection {
 public:
  // Learns the `num_dims` leading components of `samples` (rows). Each
  // component's sign is fixed (largest |entry| positive) so that the result is
  // reproducible across eigen-solvers.
  void Fit(const DescriptorMatrix& samples, int num_dims);
  // Identity projection for `dims`-dimensional data (PCA disabled).
  void SetIdentity(int dims);
  DescriptorMatrix Project(const DescriptorMatrix& descriptors) const;
  int InputDims() const { return static_cast<int>(mean_.size()); }
  int OutputDims() const { return static_cast<int>(components_.rows()); }
  // Fraction of the sample variance kept by the components (1 for identity).
  double ExplainedVariance() const { return explained_variance_; }

 private:
  Eigen::RowVectorXf mean_;
  Eigen::MatrixXf components_;  // OutputDims() x InputDims()
  bool identity_ = false;
  double explained_variance_ = 1.0;
};

}  // namespace salientgs
