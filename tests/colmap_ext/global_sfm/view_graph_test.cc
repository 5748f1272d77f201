#include "colmap_ext/global_sfm/view_graph.h"

#include <gtest/gtest.h>

#include <cmath>

namespace salientgs {
namespace {

// A complete graph fills the factor in: column counts n, n - 1, ..., 1.
TEST(CholeskyCoupling, CompleteGraphCouplesEveryImage) {
  const int n = 60;
  std::vector<std::pair<int, int>> edges;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) edges.emplace_back(a, b);
  }
  const double expected = std::sqrt((n + 1) * (2.0 * n + 1) / 6.0);
  EXPECT_NEAR(CholeskyCoupling(n, edges), expected, 1e-9);
}

// A ring of images linked to their k nearest neighbours on either side stays
// banded under the AMD ordering, whatever its length.
TEST(CholeskyCoupling, LocalGraphStaysBanded) {
  const auto ring = [](int n, int k) {
    std::vector<std::pair<int, int>> edges;
    for (int a = 0; a < n; ++a) {
      for (int d = 1; d <= k; ++d) edges.emplace_back(a, (a + d) % n);
    }
    return edges;
  };
  const double coupling_300 = CholeskyCoupling(300, ring(300, 5));
  const double coupling_1000 = CholeskyCoupling(1000, ring(1000, 5));
  EXPECT_GT(coupling_300, 5);
  EXPECT_LT(coupling_300, 40);
  EXPECT_LT(coupling_1000, 1.5 * coupling_300);
  // No edges: the factor is diagonal.
  EXPECT_EQ(CholeskyCoupling(0, {}), 0);
  EXPECT_NEAR(CholeskyCoupling(3, {}), 1, 1e-12);
}

}  // namespace
}  // namespace salientgs
