#include "cuda/include/gs_cuda/device.h"

#include <gtest/gtest.h>

namespace salientgs {
namespace {

TEST(CudaDevice, SaxpyMatchesHost) {
  if (!cuda::DeviceAvailable()) GTEST_SKIP() << "no CUDA device: " << cuda::DeviceDescription();
  std::vector<float> x(1000), y(1000), expected(1000);
  for (int i = 0; i < 1000; ++i) {
    x[i] = 0.5f * i;
    y[i] = 3.0f - i;
    expected[i] = 2.0f * x[i] + y[i];
  }
  cuda::Saxpy(2.0f, x, &y);
  for (int i = 0; i < 1000; ++i) EXPECT_FLOAT_EQ(y[i], expected[i]) << i;
  RecordProperty("device", cuda::DeviceDescription());
}

TEST(CudaDevice, NoDeviceIsReportedNotCrashed) {
  if (cuda::DeviceAvailable()) GTEST_SKIP() << "a device is present";
  std::vector<float> x(4, 1.0f), y(4, 1.0f);
  EXPECT_THROW(cuda::Saxpy(1.0f, x, &y), std::runtime_error);
  EXPECT_FALSE(cuda::DeviceDescription().empty());
}

}  // namespace
}  // namespace salientgs
