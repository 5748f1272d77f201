// Improved Fisher vectors (Perronnin, Sanchez, Mensink, ECCV 2010): gradients
// of the GMM log-likelihood w.r.t. means and variances, signed square root,
// then L2 normalisation; computed by VLFeat's vl_fisher_encode.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/retrieval/descriptor_sampling.h"
#include "colmap_ext/retrieval/gmm.h"

namespace salientgs {

// One Fisher vector per row, unit L2 norm (2 * M * D columns, laid out as
// VLFeat does: component k's mean block at [k*D, (k+1)*D), its variance block at
// [M*D + k*D, M*D + (k+1)*D)).
using FisherVectors = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline int FisherVectorDims(const GaussianMixture& gmm) { return 2 * gmm.NumComponents() * gmm.Dims(); }

// Encodes one descriptor set (rows, gmm.Dims() columns). An empty set gives
// a zero vector.
Eigen::VectorXf EncodeFisherVector(const GaussianMixture& gmm, const DescriptorMatrix& descriptors);

// Encodes images 0..num_images-1 (in parallel over images, with a progress
// bar); row i encodes descriptors_of(i), which must be thread-safe.
// Deterministic: each image is encoded on its own.
FisherVectors EncodeFisherVectors(const GaussianMixture& gmm, int num_images,
                                  const std::function<DescriptorMatrix(int)>& descriptors_of,
                                  int num_threads);

}  // namespace salientgs
