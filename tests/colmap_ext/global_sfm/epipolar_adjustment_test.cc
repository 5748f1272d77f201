#include "colmap_ext/global_sfm/epipolar_adjustment.h"

#include <gtest/gtest.h>

namespace salientgs {
namespace {

TEST(EpipolarAdjustmentOptions, CouplingBoundMustBePositive) {
  EpipolarAdjustmentOptions options;
  EXPECT_TRUE(options.Check());
  options.max_direct_solver_coupling = 0;
  EXPECT_FALSE(options.Check());
}

}  // namespace
}  // namespace salientgs
