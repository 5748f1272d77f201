#include "colmap_ext/util/bitmap.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace salientgs {

Bitmap ReadBitmap(const std::string& path, int desired_channels) {
  THROW_CHECK_MSG(desired_channels >= 0 && desired_channels <= 4, "desired_channels " << desired_channels);
  RequireFile(path, "Image");
  int w = 0, h = 0, c = 0;
  unsigned char* pixels = stbi_load(path.c_str(), &w, &h, &c, desired_channels);
  if (pixels == nullptr) THROW_ERROR("Cannot decode image " << path << ": " << stbi_failure_reason());
  Bitmap bitmap;
  bitmap.width = w;
  bitmap.height = h;
  bitmap.channels = desired_channels ? desired_channels : c;
  bitmap.data.assign(pixels, pixels + static_cast<size_t>(w) * h * bitmap.channels);
  stbi_image_free(pixels);
  return bitmap;
}

BitmapSize ReadBitmapSize(const std::string& path) {
  RequireFile(path, "Image");
  BitmapSize size;
  if (!stbi_info(path.c_str(), &size.width, &size.height, &size.channels)) {
    THROW_ERROR("Cannot read the image header of " << path << ": " << stbi_failure_reason());
  }
  return size;
}

void WriteBitmap(const std::string& path, const Bitmap& bitmap, int jpeg_quality) {
  THROW_CHECK_GT(bitmap.width, 0);
  THROW_CHECK_GT(bitmap.height, 0);
  THROW_CHECK_EQ(bitmap.data.size(), static_cast<size_t>(bitmap.width) * bitmap.height * bitmap.channels);
  const std::string ext = ToLower(path.substr(path.find_last_of('.') == std::string::npos ? path.size()
                                                                                           : path.find_last_of('.')));
  WriteFileAtomically(path, [&](const std::string& tmp) {
    int ok = 0;
    if (ext == ".png") {
      ok = stbi_write_png(tmp.c_str(), bitmap.width, bitmap.height, bitmap.channels, bitmap.data.data(),
                          bitmap.width * bitmap.channels);
    } else if (ext == ".jpg" || ext == ".jpeg") {
      ok = stbi_write_jpg(tmp.c_str(), bitmap.width, bitmap.height, bitmap.channels, bitmap.data.data(),
                          jpeg_quality);
    } else {
      THROW_ERROR("Cannot write " << path << ": unknown image extension (use .png or .jpg)");
    }
    if (!ok) THROW_ERROR("Cannot write image " << path);
  });
}

Bitmap DownscaleBitmap(const Bitmap& bitmap, int factor) {
  THROW_CHECK_GE(factor, 1);
  if (factor == 1) return bitmap;
  Bitmap out;
  out.width = bitmap.width / factor;
  out.height = bitmap.height / factor;
  out.channels = bitmap.channels;
  THROW_CHECK_MSG(out.width > 0 && out.height > 0, "downscale factor " << factor << " too large");
  out.data.resize(static_cast<size_t>(out.width) * out.height * out.channels);
  const int area = factor * factor;
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      for (int c = 0; c < out.channels; ++c) {
        int sum = 0;
        for (int dy = 0; dy < factor; ++dy) {
          for (int dx = 0; dx < factor; ++dx) sum += bitmap.At(x * factor + dx, y * factor + dy, c);
        }
        out.At(x, y, c) = static_cast<uint8_t>((sum + area / 2) / area);
      }
    }
  }
  return out;
}

}  // namespace salientgs
