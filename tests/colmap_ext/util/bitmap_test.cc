#include "colmap_ext/util/bitmap.h"

#include <fstream>

#include <gtest/gtest.h>

#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

Bitmap Gradient(int w, int h) {
  Bitmap b;
  b.width = w;
  b.height = h;
  b.channels = 3;
  b.data.resize(w * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) b.At(x, y, c) = static_cast<uint8_t>((x * 7 + y * 3 + c * 50) % 256);
  return b;
}

TEST(Bitmap, PngRoundTripIsExact) {
  testing::TempDir dir;
  const Bitmap b = Gradient(33, 17);
  WriteBitmap(dir.File("a.png"), b);
  const Bitmap r = ReadBitmap(dir.File("a.png"));
  EXPECT_EQ(r.width, 33);
  EXPECT_EQ(r.height, 17);
  EXPECT_EQ(r.channels, 3);
  EXPECT_EQ(r.data, b.data);
  const BitmapSize s = ReadBitmapSize(dir.File("a.png"));
  EXPECT_EQ(s.width, 33);
  EXPECT_EQ(s.height, 17);
}

TEST(Bitmap, JpegRoundTripIsClose) {
  testing::TempDir dir;
  const Bitmap b = Gradient(64, 48);
  WriteBitmap(dir.File("a.jpg"), b, 98);
  const Bitmap r = ReadBitmap(dir.File("a.jpg"), 3);
  ASSERT_EQ(r.data.size(), b.data.size());
  double err = 0;
  for (size_t i = 0; i < b.data.size(); ++i) err += std::abs(int(r.data[i]) - int(b.data[i]));
  EXPECT_LT(err / b.data.size(), 6.0);
}

TEST(Bitmap, DownscaleAveragesBlocks) {
  Bitmap b;
  b.width = 4;
  b.height = 2;
  b.channels = 1;
  b.data = {0, 2, 10, 20, 4, 6, 30, 40};
  const Bitmap d = DownscaleBitmap(b, 2);
  ASSERT_EQ(d.width, 2);
  ASSERT_EQ(d.height, 1);
  EXPECT_EQ(d.data[0], 3);
  EXPECT_EQ(d.data[1], 25);
}

TEST(Bitmap, BadFilesAreClearErrors) {
  testing::TempDir dir;
  std::ofstream(dir.File("bad.png")) << "not an image";
  try {
    ReadBitmap(dir.File("bad.png"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.png"), std::string::npos);
  }
  EXPECT_THROW(ReadBitmap(dir.File("missing.jpg")), Error);
  EXPECT_THROW(ReadBitmapSize(dir.File("bad.png")), Error);
  EXPECT_THROW(WriteBitmap(dir.File("x.tiff"), Gradient(2, 2)), Error);
}

}  // namespace
}  // namespace salientgs
