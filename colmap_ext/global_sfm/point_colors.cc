#include "colmap_ext/global_sfm/point_colors.h"

#include <algorithm>
#include <unordered_map>

#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

void AssignPointColors(const std::string& image_path, Reconstruction* reconstruction) {
  std::unordered_map<point3D_t, Eigen::Vector4d> sums;  // rgb sum, count
  const std::vector<image_t>& ids = reconstruction->ImageIds();
  int num_failed = 0;
  for (image_t id : ids) {
    const Image& image = reconstruction->GetImage(id);
    Bitmap bitmap;
    try {
      bitmap = ReadBitmap(JoinPaths(image_path, image.name), 3);
    } catch (const Error& e) {
      if (num_failed++ == 0) LOG(WARNING) << "No point colours from " << image.name << ": " << e.what();
      continue;
    }
    for (const Point2D& p : image.points2D) {
      if (!p.HasPoint3D()) continue;
      // 0.5-centred pixel convention: pixel (i, j) covers [i, i+1) x [j, j+1).
      const int x = std::clamp(static_cast<int>(p.xy(0)), 0, bitmap.width - 1);
      const int y = std::clamp(static_cast<int>(p.xy(1)), 0, bitmap.height - 1);
      Eigen::Vector4d& s = sums[p.point3D_id];
      s += Eigen::Vector4d(bitmap.At(x, y, 0), bitmap.At(x, y, 1), bitmap.At(x, y, 2), 1.0);
    }
  }
  if (num_failed > 0) LOG(WARNING) << num_failed << " images could not be read for point colours";
  for (const auto& [id, s] : sums) {
    if (s(3) <= 0) continue;
    Point3D& point = reconstruction->GetPoint3D(id);
    for (int c = 0; c < 3; ++c) point.color(c) = static_cast<uint8_t>(std::clamp(s(c) / s(3) + 0.5, 0.0, 255.0));
  }
}

}  // namespace salientgs
