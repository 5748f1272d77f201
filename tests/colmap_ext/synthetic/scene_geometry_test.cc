#include "colmap_ext/synthetic/scene_geometry.h"

#include <gtest/gtest.h>

#include <random>

namespace salientgs {
namespace {

// A field of many boxes and cylinders, as the grid path builds.
SceneGeometry Field(std::mt19937_64* rng) {
  SceneGeometry geometry;
  geometry.AddRectangle(Eigen::Vector3d(-10, -10, 0), Eigen::Vector3d(20, 0, 0), Eigen::Vector3d(0, 20, 0), 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 120; ++k) {
    const Eigen::Vector2d c(-9 + 18 * u(*rng), -9 + 18 * u(*rng));
    if (k % 4 == 3) {
      geometry.AddCylinder(c, 0.2 + 0.3 * u(*rng), 0.5 + 1.5 * u(*rng), 100 + k);
    } else {
      geometry.AddBox(c, Eigen::Vector3d(0.2 + 0.5 * u(*rng), 0.2 + 0.5 * u(*rng), 0.2 + 1.0 * u(*rng)),
                      M_PI * u(*rng), 100 + k);
    }
  }
  return geometry;
}

// The grid walk must find exactly the nearest hit the test of every object finds: rays from
// above, from inside the objects' height range, horizontal, vertical, along the grid's axes,
// and from outside the field.
TEST(SceneGeometry, ObjectGridFindsTheSameNearestHitAsTestingEveryObject) {
  std::mt19937_64 rng(3);
  const SceneGeometry brute = Field(&rng);
  std::mt19937_64 same(3);
  SceneGeometry gridded = Field(&same);
  gridded.BuildObjectGrid(1.3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0, object_hits = 0;
  for (int k = 0; k < 20000; ++k) {
    Eigen::Vector3d origin(12 * u(rng), 12 * u(rng), 1.2 + 2.5 * u(rng));
    Eigen::Vector3d direction(u(rng), u(rng), 0.8 * u(rng) - 0.3);
    switch (k % 8) {
      case 0: direction.z() = 0; break;                             // horizontal
      case 1: direction = Eigen::Vector3d(0, 0, -1); break;         // straight down
      case 2: direction = Eigen::Vector3d(1, 0, -0.2); break;       // along x
      case 3: direction = Eigen::Vector3d(0, -1, -0.1); break;      // along -y
      case 4: origin.x() = 25; direction = Eigen::Vector3d(-1, 0.1 * u(rng), -0.05); break;  // from outside
      default: break;
    }
    direction.normalize();
    const auto expected = brute.Intersect(origin, direction);
    const auto actual = gridded.Intersect(origin, direction);
    ASSERT_EQ(expected.has_value(), actual.has_value()) << "ray " << k;
    if (!expected) continue;
    ++hits;
    object_hits += expected->point.z() > 1e-9;
    ASSERT_NEAR(expected->t, actual->t, 1e-12) << "ray " << k;
    ASSERT_EQ(expected->texture_seed, actual->texture_seed) << "ray " << k;
  }
  // The rays test something: many hit a surface (a quarter go up or level, past the field),
  // thousands of them an object.
  EXPECT_GT(hits, 6000);
  EXPECT_GT(object_hits, 3000);
}

TEST(SceneGeometry, AddingASurfaceAfterTheGridKeepsItVisible) {
  SceneGeometry geometry;
  geometry.AddBox(Eigen::Vector2d(0, 0), Eigen::Vector3d(0.5, 0.5, 0.5), 0, 1);
  geometry.BuildObjectGrid();
  geometry.AddCylinder(Eigen::Vector2d(5, 0), 0.5, 1.0, 2);  // drops the grid
  const auto hit = geometry.Intersect(Eigen::Vector3d(5, -3, 0.5), Eigen::Vector3d(0, 1, 0));
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 2.5, 1e-12);
}

}  // namespace
}  // namespace salientgs
