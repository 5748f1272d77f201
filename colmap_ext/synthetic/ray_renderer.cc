#include "colmap_ext/synthetic/ray_renderer.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/util/logging.h"

namespace salientgs {

bool RenderOptions::Check() const {
  CHECK_OPTION_GE(samples_per_axis, 1);
  CHECK_OPTION_LE(samples_per_axis, 16);
  return texture.Check();
}

Eigen::Vector3d TraceRay(const SceneGeometry& geometry, const Eigen::Vector3d& origin,
                         const Eigen::Vector3d& direction, const ProceduralTextureOptions& texture) {
  const std::optional<SurfaceHit> hit = geometry.Intersect(origin, direction);
  if (!hit) return SkyColor(direction);
  return ShadeSurface(ProceduralAlbedo(hit->st, hit->texture_seed, texture), hit->normal);
}

Eigen::Vector3d SurfaceColor(const SurfaceSample& sample, const ProceduralTextureOptions& texture) {
  return ShadeSurface(ProceduralAlbedo(sample.st, sample.texture_seed, texture), sample.normal);
}

void PixelRay(const Camera& camera, const Rigid3d& cam_from_world, const Eigen::Vector2d& xy,
              Eigen::Vector3d* origin, Eigen::Vector3d* direction) {
  const Eigen::Vector2d uv = camera.CamFromImg(xy);
  *origin = cam_from_world.Center();
  *direction = (cam_from_world.rotation.conjugate() * uv.homogeneous()).normalized();
}

std::vector<uint8_t> RenderView(const SceneGeometry& geometry, const Camera& camera,
                                const Rigid3d& cam_from_world, const RenderOptions& options) {
  THROW_CHECK_MSG(options.Check(), "invalid render options (see the log)");
  const int width = static_cast<int>(camera.width), height = static_cast<int>(camera.height);
  const int n = options.samples_per_axis;
  std::vector<uint8_t> rgb(static_cast<size_t>(width) * height * 3);
#pragma omp parallel for schedule(dynamic, 4)
  for (int row = 0; row < height; ++row) {
    Eigen::Vector3d origin, direction;
    for (int col = 0; col < width; ++col) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          const Eigen::Vector2d xy(col + (sx + 0.5) / n, row + (sy + 0.5) / n);
          PixelRay(camera, cam_from_world, xy, &origin, &direction);
          sum += TraceRay(geometry, origin, direction, options.texture);
        }
      }
      const Eigen::Vector3d c = sum / (n * n);
      uint8_t* out = &rgb[(static_cast<size_t>(row) * width + col) * 3];
      for (int k = 0; k < 3; ++k) out[k] = static_cast<uint8_t>(std::clamp(std::lround(255.0 * c(k)), 0L, 255L));
    }
  }
  return rgb;
}

}  // namespace salientgs
