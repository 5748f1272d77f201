// Writing a SyntheticScene: image files (stb) and the ground-truth text model.
#include <stb_image_write.h>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/synthetic/synthetic_scene.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace salientgs {

void WriteRgbImage(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb,
                   int jpeg_quality) {
  THROW_CHECK_MSG(width > 0 && height > 0 && rgb.size() == static_cast<size_t>(width) * height * 3,
                  "image " << path << ": " << rgb.size() << " bytes for " << width << "x" << height);
  const std::string lower = ToLower(path);
  int ok = 0;
  if (EndsWith(lower, ".png")) {
    ok = stbi_write_png(path.c_str(), width, height, 3, rgb.data(), width * 3);
  } else if (EndsWith(lower, ".jpg") || EndsWith(lower, ".jpeg")) {
    ok = stbi_write_jpg(path.c_str(), width, height, 3, rgb.data(), jpeg_quality);
  } else {
    THROW_ERROR("Cannot write image " << path << ": the extension must be .png, .jpg or .jpeg");
  }
  if (!ok) THROW_ERROR("Cannot write image " << path << " (stb_image_write failed: disk full or no permission?)");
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
