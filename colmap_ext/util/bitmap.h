// The product's one image reader/writer (PNG, JPEG, BMP, TGA through stb),
// small enough for the GPU binary's dependency closure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace salientgs {

// 8-bit image, rows top to bottom, channels interleaved.
struct Bitmap {
  int width = 0;
  int height = 0;
  int channels = 0;  // 1 gray, 3 RGB, 4 RGBA
  std::vector<uint8_t> data;

  uint8_t& At(int x, int y, int c) { return data[(static_cast<size_t>(y) * width + x) * channels + c]; }
  uint8_t At(int x, int y, int c) const { return data[(static_cast<size_t>(y) * width + x) * channels + c]; }
};

struct BitmapSize {
  int width = 0;
  int height = 0;
  int channels = 0;
};

// Throws salientgs::Error naming the file when it is missing or not an image.
// desired_channels 0 keeps the file's channels; 1, 3 or 4 converts.
Bitmap ReadBitmap(const std::string& path, int desired_channels = 0);
// Reads only the header.
BitmapSize ReadBitmapSize(const std::string& path);
// Format from the extension (.png, .jpg/.jpeg); written atomically.
void WriteBitmap(const std::string& path, const Bitmap& bitmap, int jpeg_quality = 95);
// Box-filter downscale by an integer factor (area average; sizes rounded down).
Bitmap DownscaleBitmap(const Bitmap& bitmap, int factor);

}  // namespace salientgs
