// Textured geometry of the rendered synthetic scenes: rectangles (the ground
// plane, box faces) and vertical cylinders with a top cap, each with a surface
// parameterisation in world units for the procedural texture. Ray casting and
// area-uniform surface sampling for the ground-truth points. Each box and
// cylinder has a bounding box, and BuildObjectGrid() files them in a uniform
// grid over the ground that a ray walks front to back, stopping at its first
// hit: scenes of hundreds of objects (the grid path of the scaling benchmark)
// then cost a ray only the objects near it.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/synthetic/procedural_texture.h"

namespace salientgs {

struct SurfaceHit {
  double t = 0;                 // ray parameter (distance for a unit direction)
  Eigen::Vector3d point;        // world coordinates
  Eigen::Vector3d normal;       // unit, facing the ray origin's side
  Eigen::Vector2d st;           // texture coordinates (world units along the surface)
  uint32_t texture_seed = 0;
};

struct SurfaceSample {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
  Eigen::Vector2d st;
  uint32_t texture_seed = 0;
};

class SceneGeometry {
 public:
  // A rectangle origin + a * edge_u + b * edge_v, (a, b) in [0, 1]^2; the
  // normal is edge_u x edge_v. One-sided for sampling, two-sided for rays.
  void AddRectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& edge_u,
                    const Eigen::Vector3d& edge_v, uint32_t texture_seed);
  // Ground z = 0 over [-half_extent, half_extent]^2.
  void AddGroundPlane(double half_extent, uint32_t texture_seed);
  // A box standing on the ground: centre (x, y), half sizes, yaw about +z.
  // Five rectangles (no bottom), each with its own texture.
  void AddBox(const Eigen::Vector2d& center, const Eigen::Vector3d& half_size, double yaw,
              uint32_t texture_seed);
  // A vertical cylinder standing on the ground, with a top cap.
  void AddCylinder(const Eigen::Vector2d& center, double radius, double height, uint32_t texture_seed);

  // Files the objects in a uniform xy grid of `cell_size` for Intersect(); adding a surface
  // afterwards drops the grid (Intersect then tests every object's bounds).
  void BuildObjectGrid(double cell_size = 1.5);

  // Nearest hit with t > min_t, or nullopt.
  std::optional<SurfaceHit> Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                      double min_t = 1e-9) const;
  // Points uniformly distributed over the total surface area.
  std::vector<SurfaceSample> SampleSurface(int num_samples, std::mt19937_64* rng) const;

  double TotalArea() const;
  size_t NumRectangles() const { return rectangles_.size(); }
  size_t NumCylinders() const { return cylinders_.size(); }

 private:
  struct Rectangle {
    Eigen::Vector3d origin, edge_u, edge_v, normal;
    double length_u, length_v;
    uint32_t texture_seed;
  };
  struct Cylinder {
    Eigen::Vector2d center;
    double radius, height;
    uint32_t texture_seed;
  };
  // A box's rectangles [rectangle_begin, rectangle_end) or one cylinder (cylinder >= 0), inside
  // the axis-aligned [lower, upper].
  struct BoundedObject {
    Eigen::Vector3d lower, upper;
    size_t rectangle_begin = 0, rectangle_end = 0;
    int cylinder = -1;
  };
  std::vector<Rectangle> rectangles_;
  std::vector<Cylinder> cylinders_;
  std::vector<BoundedObject> objects_;
  std::vector<size_t> unbounded_rectangles_;  // the ground and rectangles added on their own
  struct ObjectGrid {
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();
    double cell_size = 0, z_lower = 0, z_upper = 0;
    int num_x = 0, num_y = 0;
    std::vector<std::vector<int>> cells;  // object indices, row-major (y, x)
  };
  std::optional<ObjectGrid> grid_;
};

// Fixed, view-independent lighting (Lambert + ambient): every view sees a
// surface point with the same colour, as COLMAP and 3DGS assume.
Eigen::Vector3d ShadeSurface(const Eigen::Vector3d& albedo, const Eigen::Vector3d& normal);
// Smooth, featureless sky for rays that hit nothing.
Eigen::Vector3d SkyColor(const Eigen::Vector3d& direction);

}  // namespace salientgs
