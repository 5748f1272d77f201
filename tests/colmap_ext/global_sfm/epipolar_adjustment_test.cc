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

TEST(EpipolarAdjustmentOptions, PruningRoundsConvergeNoTighterThanTheLast) {
  EpipolarAdjustmentOptions options;
  options.pruning_round_function_tolerance = 0.1 * options.function_tolerance;
  EXPECT_FALSE(options.Check());
  options.pruning_round_function_tolerance = options.function_tolerance;
  EXPECT_TRUE(options.Check());
}

}  // namespace
}  // namespace salientgs
