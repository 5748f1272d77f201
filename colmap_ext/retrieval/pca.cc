#include "colmap_ext/retrieval/pca.h"

#include <Eigen/Eigenvalues>

#include "colmap_ext/util/logging.h"

namespace salientgs {

void PcaProjection::Fit(const DescriptorMatrix& samples, int num_dims) {
  THROW_CHECK_GT(samples.rows(), 1);
  THROW_CHECK_GE(num_dims, 1);
  THROW_CHECK_LE(num_dims, samples.cols());
  // Double precision for the covariance: sums over ~1e5 rows.
  const Eigen::MatrixXd x = samples.cast<double>();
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
