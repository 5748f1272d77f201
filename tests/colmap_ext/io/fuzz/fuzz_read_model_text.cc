// libFuzzer target: the text model readers (cameras.txt, images.txt, points3D.txt; the first byte
// picks one) must accept or throw salientgs::Error, never crash, and what they accept is finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/logging.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  salientgs::Reconstruction rec;
  try {
    switch (data[0] % 3) {
      case 0: salientgs::ParseCamerasText(text, "cameras.txt", &rec); break;
      case 1: salientgs::ParseImagesText(text, "images.txt", &rec); break;
      default: salientgs::ParsePoints3DText(text, "points3D.txt", &rec); break;
    }
  } catch (const salientgs::Error&) {
    return 0;
  }
  for (const auto& [id, camera] : rec.Cameras())
    for (double p : camera.params)
      if (!std::isfinite(p)) std::abort();
  for (const auto& [id, image] : rec.Images()) {
    if (!image.cam_from_world.translation.allFinite()) std::abort();
    for (const auto& p : image.points2D)
      if (!p.xy.allFinite()) std::abort();
  }
  for (const auto& [id, point] : rec.Points3D())
    if (!point.xyz.allFinite()) std::abort();
  return 0;
}
