// CPU (the specification) vs CUDA parity of the per-pair reductions of
// relative translations and epipolar adjustment, on random pairs. Skips
// without CUDA or a GPU.
#include <cmath>

#include <gtest/gtest.h>

#include "colmap_ext/global_sfm/pair_reductions.h"
#include "cuda/include/gs_cuda/device.h"
#include "cuda/include/gs_cuda/sfm_math.h"
#include "tests/colmap_ext/global_sfm/pair_reduction_scenes.h"

namespace salientgs {
namespace {

class PairReductionsParity : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!cuda::BuiltWithCuda() || !cuda::DeviceAvailable()) {
      GTEST_SKIP() << "no CUDA device: " << cuda::DeviceDescription();
    }
    in_ = testing::MakeRandomPairInputs(200, 5000, 17);
  }
  testing::RandomPairInputs in_;
};

// Both sides sum the same double terms in different orders (and nvcc may fuse
// multiply-adds): relative agreement to ~1e-12 is expected.
void ExpectClose(const std::vector<double>& cpu, const std::vector<double>& gpu, double tolerance) {
  ASSERT_EQ(cpu.size(), gpu.size());
  double scale = 0;
  for (double v : cpu) scale = std::max(scale, std::abs(v));
  for (size_t k = 0; k < cpu.size(); ++k) {
    ASSERT_NEAR(cpu[k], gpu[k], tolerance * (scale + 1e-300)) << "entry " << k;
  }
}

// Masks agree except where the CPU error sits within rounding of the threshold.
template <typename ErrorFn>
void ExpectSameMask(const std::vector<uint8_t>& cpu, const std::vector<uint8_t>& gpu, double threshold,
                    ErrorFn error) {
  ASSERT_EQ(cpu.size(), gpu.size());
  for (size_t k = 0; k < cpu.size(); ++k) {
    if (cpu[k] != gpu[k]) EXPECT_NEAR(error(k), threshold, 1e-12) << "match " << k;
  }
}

TEST_F(PairReductionsParity, EpipolarForms) {
  const PairReducer cpu(in_.set, false), gpu(in_.set, true);
  ASSERT_TRUE(gpu.UsesCuda());
  for (const bool least_squares : {false, true}) {
    std::vector<double> forms_cpu, forms_gpu;
    std::vector<int64_t> counts_cpu, counts_gpu;
    cpu.EpipolarForms(in_.f, in_.active, least_squares, 1e-4, &forms_cpu, &counts_cpu);
    gpu.EpipolarForms(in_.f, in_.active, least_squares, 1e-4, &forms_gpu, &counts_gpu);
    EXPECT_EQ(counts_cpu, counts_gpu);
    for (int p = 0; p < in_.set.NumPairs(); ++p) {
      const size_t n = sfm_math::kNumEpipolarFormEntries;
      ExpectClose(std::vector<double>(forms_cpu.begin() + n * p, forms_cpu.begin() + n * (p + 1)),
                  std::vector<double>(forms_gpu.begin() + n * p, forms_gpu.begin() + n * (p + 1)), 1e-11);
    }
  }
}

TEST_F(PairReductionsParity, EpipolarPrune) {
  const PairReducer cpu(in_.set, false), gpu(in_.set, true);
  const double threshold = 0.05;
  std::vector<uint8_t> mask_cpu, mask_gpu;
  cpu.EpipolarPrune(in_.f, in_.active, threshold, &mask_cpu);
  gpu.EpipolarPrune(in_.f, in_.active, threshold, &mask_gpu);
  size_t kept = 0;
  for (uint8_t m : mask_cpu) kept += m;
  EXPECT_GT(kept, 0u);
  EXPECT_LT(kept, mask_cpu.size() / 2);  // the threshold cuts into the random errors
  ExpectSameMask(mask_cpu, mask_gpu, threshold, [&](size_t k) {
    size_t p = 0;
    while (static_cast<size_t>(in_.set.offsets[p + 1]) <= k) ++p;
    double a[9];
    sfm_math::EpipolarRow(&in_.set.bearings[3 * in_.set.matches[2 * k]], &in_.set.bearings[3 * in_.set.matches[2 * k + 1]], a);
    return std::abs(sfm_math::Dot9(a, &in_.f[9 * p]));
  });
}

TEST_F(PairReductionsParity, TranslationReductions) {
  const PairReducer cpu(in_.set, false), gpu(in_.set, true);
  const double min_sin = std::sin(2.0 * M_PI / 180), max_error = 0.05;
  for (const bool unweighted : {true, false}) {
    std::vector<double> forms_cpu, forms_gpu;
    cpu.TranslationForms(in_.R, in_.t, in_.fit, min_sin, unweighted, 1e-4, &forms_cpu);
    gpu.TranslationForms(in_.R, in_.t, in_.fit, min_sin, unweighted, 1e-4, &forms_gpu);
    for (int p = 0; p < in_.set.NumPairs(); ++p) {
      const size_t n = sfm_math::kNumTranslationFormEntries;
      ExpectClose(std::vector<double>(forms_cpu.begin() + n * p, forms_cpu.begin() + n * (p + 1)),
                  std::vector<double>(forms_gpu.begin() + n * p, forms_gpu.begin() + n * (p + 1)), 1e-11);
    }
  }
  std::vector<int> pos_cpu, neg_cpu, pos_gpu, neg_gpu;
  cpu.TranslationSigns(in_.R, in_.t, in_.active, min_sin, max_error, &pos_cpu, &neg_cpu);
  gpu.TranslationSigns(in_.R, in_.t, in_.active, min_sin, max_error, &pos_gpu, &neg_gpu);
  EXPECT_EQ(pos_cpu, pos_gpu);
  EXPECT_EQ(neg_cpu, neg_gpu);
  std::vector<uint8_t> mask_cpu = in_.active, mask_gpu = in_.active;
  std::vector<int> support_cpu, support_gpu;
  cpu.TranslationSupport(in_.R, in_.t, min_sin, max_error, &mask_cpu, &support_cpu);
  gpu.TranslationSupport(in_.R, in_.t, min_sin, max_error, &mask_gpu, &support_gpu);
  EXPECT_EQ(support_cpu, support_gpu);
  EXPECT_EQ(mask_cpu, mask_gpu);
  int total = 0;
  for (int s : support_cpu) total += s;
  EXPECT_GT(total, 0);
}

}  // namespace
}  // namespace salientgs
