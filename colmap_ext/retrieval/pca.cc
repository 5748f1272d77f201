#include "colmap_ext/retrieval/pca.h"

#include <Eigen/Eigenvalues>

#include "colmap_ext/util/logging.h"

namespace salientgs {

void PcaProjection::Fit(const DescriptorMatrix& samples, int num_dims) {
  THROW_CHECK_GT(samples.rows(), 1);
  THROW_CHECK_GE(num_dims, 1);
  THROW_CHECK_LE(num_dims, samples.cols());
  // A 128x128 covariance is well determined by a few thousand rows; an even
  // stride over at most kMaxRows keeps PCA far cheaper than the GMM.
  constexpr Eigen::Index kMaxRows = 20000;
  const Eigen::Index stride = (samples.rows() + kMaxRows - 1) / kMaxRows;
  Eigen::MatrixXd x((samples.rows() + stride - 1) / stride, samples.cols());
  for (Eigen::Index r = 0; r < x.rows(); ++r) x.row(r) = samples.row(r * stride).cast<double>();
  const Eigen::RowVectorXd mean = x.colwise().mean();
  const Eigen::MatrixXd centred = x.rowwise() - mean;
  const Eigen::MatrixXd covariance = centred.transpose() * centred / double(x.rows() - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance);
  THROW_CHECK_MSG(solver.info() == Eigen::Success, "PCA eigen-decomposition failed");
  const Eigen::Index d = covariance.rows();
  components_.resize(num_dims, d);
  double kept = 0;
  for (int k = 0; k < num_dims; ++k) {
    Eigen::VectorXd v = solver.eigenvectors().col(d - 1 - k);  // eigenvalues ascend
    Eigen::Index arg;
    v.cwiseAbs().maxCoeff(&arg);
    if (v(arg) < 0) v = -v;
    components_.row(k) = v.transpose().cast<float>();
    kept += solver.eigenvalues()(d - 1 - k);
  }
  const double total = solver.eigenvalues().sum();
  explained_variance_ = total > 0 ? kept / total : 1.0;
  mean_ = mean.cast<float>();
  identity_ = false;
}

void PcaProjection::SetIdentity(int dims) {
  mean_ = Eigen::RowVectorXf::Zero(dims);
  components_ = Eigen::MatrixXf::Identity(dims, dims);
  identity_ = true;
  explained_variance_ = 1.0;
}

DescriptorMatrix PcaProjection::Project(const DescriptorMatrix& descriptors) const {
  THROW_CHECK_EQ(descriptors.cols(), InputDims());
  if (identity_) return descriptors;
  return (descriptors.rowwise() - mean_) * components_.transpose();
}

}  // namespace salientgs
