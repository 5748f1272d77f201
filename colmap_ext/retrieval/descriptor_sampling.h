// Turning COLMAP's stored SIFT descriptors into float RootSIFT rows, and the
// seeded sampling that keeps encoding and vocabulary training bounded.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/io/features.h"

namespace salientgs {

// One descriptor per row, float.
using DescriptorMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// `count` distinct indices in [0, num_rows), ascending; all rows when
// num_rows <= count. The choice depends only on (num_rows, count, seed).
std::vector<int> SampleRowIndices(int num_rows, int count, uint64_t seed);

// COLMAP stores RootSIFT scaled to an L2 norm of ~512 as uint8; this returns
// the selected rows as unit-norm floats (a zero row stays zero).
DescriptorMatrix ToUnitRootSift(const FeatureDescriptors& descriptors, const std::vector<int>& rows);

// A seed for image `image_index` derived from the user seed, so that each
// image's sample is independent of the others and of thread scheduling.
uint64_t ImageSeed(uint64_t seed, uint64_t image_index);

// The seeded subset of at most `max_rows` descriptors of image `image_index`
// (all of them when it has fewer). Idempotent: sampling a sample returns it.
FeatureDescriptors SampleImageDescriptors(const FeatureDescriptors& descriptors, int max_rows,
                                          uint64_t seed, uint64_t image_index);

// Up to `max_total` unit RootSIFT rows drawn evenly (seeded) from all images,
// for training PCA and the GMM.
DescriptorMatrix SampleTrainingDescriptors(const std::vector<FeatureDescriptors>& per_image,
                                           int max_total, uint64_t seed);

}  // namespace salientgs
