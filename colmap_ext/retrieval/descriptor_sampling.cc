#include "colmap_ext/retrieval/descriptor_sampling.h"

#include <algorithm>
#include <numeric>
#include <random>

#include "colmap_ext/util/logging.h"

namespace salientgs {

std::vector<int> SampleRowIndices(int num_rows, int count, uint64_t seed) {
  THROW_CHECK_GE(num_rows, 0);
  THROW_CHECK_GE(count, 0);
  std::vector<int> indices(num_rows);
  std::iota(indices.begin(), indices.end(), 0);
  if (num_rows <= count) return indices;
  // Partial Fisher-Yates with our own draws: std::uniform_int_distribution is
  // implementation-defined, and the sample must not change between compilers.
  std::mt19937_64 rng(seed);
  for (int i = 0; i < count; ++i) {
    const uint64_t span = static_cast<uint64_t>(num_rows - i);
    const int j = i + static_cast<int>(rng() % span);
    std::swap(indices[i], indices[j]);
  }
  indices.resize(count);
  std::sort(indices.begin(), indices.end());
  return indices;
}

DescriptorMatrix ToUnitRootSift(const FeatureDescriptors& descriptors, const std::vector<int>& rows) {
  DescriptorMatrix out(static_cast<Eigen::Index>(rows.size()), descriptors.cols());
  for (size_t r = 0; r < rows.size(); ++r) {
    THROW_CHECK_LT(rows[r], descriptors.rows());
    out.row(r) = descriptors.row(rows[r]).cast<float>();
    const float norm = out.row(r).norm();
    if (norm > 0) out.row(r) /= norm;
  }
  return out;
}

uint64_t ImageSeed(uint64_t seed, uint64_t image_index) {
  // splitmix64 of (seed, index): well-mixed, platform-independent.
  uint64_t z = seed * 0x9E3779B97F4A7C15ull + image_index + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

FeatureDescriptors SampleImageDescriptors(const FeatureDescriptors& descriptors, int max_rows,
                                          uint64_t seed, uint64_t image_index) {
  if (descriptors.rows() <= max_rows) return descriptors;
  const std::vector<int> rows =
      SampleRowIndices(static_cast<int>(descriptors.rows()), max_rows, ImageSeed(seed, image_index));
  FeatureDescriptors out(static_cast<Eigen::Index>(rows.size()), descriptors.cols());
  for (size_t r = 0; r < rows.size(); ++r) out.row(r) = descriptors.row(rows[r]);
  return out;
}

DescriptorMatrix SampleTrainingDescriptors(const std::vector<FeatureDescriptors>& per_image,
                                           int max_total, uint64_t seed) {
  THROW_CHECK(!per_image.empty());
  Eigen::Index dims = 0;
  for (const auto& d : per_image) dims = std::max(dims, d.cols());
  int64_t total = 0;
  for (const auto& d : per_image) total += d.rows();
  // The same share from every image (more from an image when others run short).
  std::vector<int> take(per_image.size(), 0);
  int64_t budget = std::min<int64_t>(max_total, total);
  while (budget > 0) {
    int open = 0;
    for (size_t i = 0; i < per_image.size(); ++i) open += take[i] < per_image[i].rows();
    const int64_t share = std::max<int64_t>(1, budget / std::max(open, 1));
    for (size_t i = 0; i < per_image.size() && budget > 0; ++i) {
      const int64_t extra = std::min<int64_t>({share, per_image[i].rows() - take[i], budget});
      take[i] += static_cast<int>(extra);
      budget -= extra;
    }
  }
  DescriptorMatrix out(std::min<int64_t>(max_total, total), dims);
  Eigen::Index row = 0;
  for (size_t i = 0; i < per_image.size(); ++i) {
    if (take[i] == 0) continue;
    THROW_CHECK_EQ(per_image[i].cols(), dims);
    const std::vector<int> rows = SampleRowIndices(static_cast<int>(per_image[i].rows()), take[i],
                                                   ImageSeed(seed ^ 0x7261696eull, i));
    out.middleRows(row, rows.size()) = ToUnitRootSift(per_image[i], rows);
    row += rows.size();
  }
  THROW_CHECK_EQ(row, out.rows());
  return out;
}

}  // namespace salientgs
