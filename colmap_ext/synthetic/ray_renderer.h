// Renders SceneGeometry through a COLMAP camera by ray casting, with a
// regular grid of samples per pixel (anti-aliasing) and 8-bit RGB output.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/io/camera.h"
#include "colmap_ext/io/rigid3.h"
#include "colmap_ext/synthetic/procedural_texture.h"
#include "colmap_ext/synthetic/scene_geometry.h"

namespace salientgs {

struct RenderOptions {
  // samples_per_axis^2 samples per pixel, box-filtered.
  int samples_per_axis = 2;
  ProceduralTextureOptions texture;

  bool Check() const;
};

// Colour seen along a ray (shaded surface, else the sky), in [0, 1]^3.
Eigen::Vector3d TraceRay(const SceneGeometry& geometry, const Eigen::Vector3d& origin,
                         const Eigen::Vector3d& direction, const ProceduralTextureOptions& texture);
// Colour of a surface point as every view sees it (the GT point colour).
Eigen::Vector3d SurfaceColor(const SurfaceSample& sample, const ProceduralTextureOptions& texture);

// Row-major width x height x 3 bytes. Pixel (col, row) covers
// [col, col + 1) x [row, row + 1) in COLMAP's pixel convention.
std::vector<uint8_t> RenderView(const SceneGeometry& geometry, const Camera& camera,
                                const Rigid3d& cam_from_world, const RenderOptions& options);

// The world-space ray through pixel coordinates `xy` (unit direction).
void PixelRay(const Camera& camera, const Rigid3d& cam_from_world, const Eigen::Vector2d& xy,
              Eigen::Vector3d* origin, Eigen::Vector3d* direction);

}  // namespace salientgs
