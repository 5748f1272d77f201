// Writing a SyntheticScene: image files (the product's Bitmap writer) and the ground-truth text model.

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/synthetic/synthetic_scene.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

void WriteRgbImage(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb,
                   int jpeg_quality) {
  THROW_CHECK_MSG(width > 0 && height > 0 && rgb.size() == static_cast<size_t>(width) * height * 3,
                  "image " << path << ": " << rgb.size() << " bytes for " << width << "x" << height);
  Bitmap bitmap;
  bitmap.width = width;
  bitmap.height = height;
  bitmap.channels = 3;
  bitmap.data = rgb;
  WriteBitmap(path, bitmap, jpeg_quality);
}

void WriteSyntheticScene(const SyntheticScene& scene, const std::string& output_dir,
                         const SyntheticSceneOptions& options) {
  CreateDirIfNotExists(output_dir);
  WriteDirAtomically(JoinPaths(output_dir, "images"), [&](const std::string& tmp_dir) {
    for (const SyntheticView& view : scene.views) {
      THROW_CHECK_MSG(!view.rgb.empty(), "view " << view.name << " was not rendered");
      WriteRgbImage(JoinPaths(tmp_dir, view.name), view.width, view.height, view.rgb, options.jpeg_quality);
    }
  });
  WriteModelAtomically(JoinPaths(output_dir, "gt"), scene.ground_truth, ModelFormat::kText);
  LOG(INFO) << "Wrote " << scene.views.size() << " images to " << JoinPaths(output_dir, "images")
            << " and the ground truth to " << JoinPaths(output_dir, "gt");
}

}  // namespace salientgs
