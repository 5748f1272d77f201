#include "colmap_ext/synthetic/synthetic_descriptors.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/synthetic/random.h"

namespace salientgs {
namespace {

constexpr int kDim = 128;
constexpr uint64_t kTagBase = 11, kTagObservation = 12;

// As SIFT: L2-normalise, clip at 0.2, re-normalise; then as COLMAP's l1_root:
// L1-normalise, square root (RootSIFT), scale by 512, round, clamp.
void Quantize(float* v, uint8_t* out) {
  for (int pass = 0; pass < 2; ++pass) {
    double l2 = 0;
    for (int d = 0; d < kDim; ++d) l2 += double(v[d]) * v[d];
    const float inv = static_cast<float>(1.0 / std::max(std::sqrt(l2), 1e-12));
    for (int d = 0; d < kDim; ++d) v[d] = pass == 0 ? std::min(v[d] * inv, 0.2f) : v[d] * inv;
  }
  double l1 = 0;
  for (int d = 0; d < kDim; ++d) l1 += v[d];
  for (int d = 0; d < kDim; ++d) {
    const double q = std::round(512.0 * std::sqrt(v[d] / std::max(l1, 1e-12)));
    out[d] = static_cast<uint8_t>(std::min(255.0, q));
  }
}

}  // namespace

std::vector<FeatureDescriptors> SynthesizeDescriptors(
    int seed, size_t num_points, const std::vector<std::vector<uint32_t>>& point_of_keypoint,
    double relative_noise) {
  // Log-normal histogram bins: a few strong bins, many weak ones, as SIFT.
  std::vector<float> base(num_points * kDim);
  std::mt19937_64 rng = RandomSubStream(seed, kTagBase, 0);
  std::normal_distribution<float> normal(0.f, 1.f);
  for (auto& b : base) b = std::exp(1.0f * normal(rng));

  const int n_img = static_cast<int>(point_of_keypoint.size());
  std::vector<FeatureDescriptors> descriptors(n_img);
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < n_img; ++i) {
    std::mt19937_64 image_rng = RandomSubStream(seed, kTagObservation, i);
    std::normal_distribution<float> noise(0.f, static_cast<float>(relative_noise));
    const auto& points = point_of_keypoint[i];
    FeatureDescriptors& d = descriptors[i];
    d.resize(points.size(), kDim);
    float v[kDim];
    for (size_t k = 0; k < points.size(); ++k) {
      const float* b = &base[static_cast<size_t>(points[k]) * kDim];
      for (int c = 0; c < kDim; ++c) v[c] = b[c] * std::exp(noise(image_rng));
      Quantize(v, d.row(k).data());
    }
  }
  return descriptors;
}

}  // namespace salientgs
