// Readers on broken input: every failure is a salientgs::Error naming the
// file, never a crash, hang or giant allocation.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/logging.h"
#include "tests/colmap_ext/io/io_test_utils.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

using testing::ReadBytes;
using testing::TempDir;
using testing::WriteBytes;

using Parser = void (*)(const std::string&, const std::string&, Reconstruction*);

struct BinFile {
  const char* name;
  Parser parse;
};
const BinFile kBinFiles[] = {{"cameras.bin", ParseCamerasBinary},
                             {"images.bin", ParseImagesBinary},
                             {"points3D.bin", ParsePoints3DBinary}};

std::string ErrorOf(Parser parse, const std::string& bytes) {
  Reconstruction rec;
  try {
    parse(bytes, "test.bin", &rec);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class BadBinaryInput : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::SyntheticModelOptions options;
    options.num_images = 3;
    options.num_points = 6;
    options.num_untriangulated = 1;
    options.all_camera_models = true;
    options.num_cameras = 3;
    WriteModel(tmp_.path(), testing::MakeSyntheticReconstruction(options));
  }
  TempDir tmp_;
};

TEST_F(BadBinaryInput, EveryTruncationIsAnErrorNamingTheFile) {
  for (const BinFile& f : kBinFiles) {
    const std::string bytes = ReadBytes(tmp_.File(f.name));
    ASSERT_EQ(ErrorOf(f.parse, bytes), "") << f.name;
    for (size_t len = 0; len < bytes.size(); ++len) {
      const std::string error = ErrorOf(f.parse, bytes.substr(0, len));
      EXPECT_NE(error.find("test.bin"), std::string::npos) << f.name << " prefix " << len << ": " << error;
    }
    // Trailing garbage is reported too.
    EXPECT_NE(ErrorOf(f.parse, bytes + "x"), "") << f.name;
  }
}

TEST_F(BadBinaryInput, RandomBitFlipsNeverCrash) {
  std::mt19937 rng(1234);
  for (const BinFile& f : kBinFiles) {
    const std::string bytes = ReadBytes(tmp_.File(f.name));
    std::uniform_int_distribution<size_t> pos(0, bytes.size() - 1);
    std::uniform_int_distribution<int> bit(0, 7), nflips(1, 4);
    int num_errors = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      std::string corrupt = bytes;
      for (int k = nflips(rng); k > 0; --k) corrupt[pos(rng)] ^= static_cast<char>(1 << bit(rng));
      const std::string error = ErrorOf(f.parse, corrupt);
      if (!error.empty()) {
        ++num_errors;
        EXPECT_NE(error.find("test.bin"), std::string::npos) << error;
      }
    }
    // Some flips only change values (accepted); count-changing ones must fail.
    EXPECT_GT(num_errors, 0) << f.name;
  }
}

TEST(BadModelInput, RandomTextMutationsNeverCrash) {
  TempDir tmp;
  testing::SyntheticModelOptions options;
  options.num_images = 3;
  options.num_points = 8;
  WriteModel(tmp.path(), testing::MakeSyntheticReconstruction(options), ModelFormat::kText);
  using TextReader = void (*)(const std::string&, Reconstruction*);
  const std::vector<std::pair<const char*, TextReader>> files = {
      {"cameras.txt", ReadCamerasText}, {"images.txt", ReadImagesText}, {"points3D.txt", ReadPoints3DText}};
  const std::string alphabet = "0123456789 -.e#\n\tx+";
  std::mt19937 rng(99);
  for (const auto& [name, read] : files) {
    const std::string text = ReadBytes(tmp.File(name));
    const std::string mutated_path = tmp.File(std::string("mutated_") + name);
    std::uniform_int_distribution<size_t> pos(0, text.size() - 1);
    std::uniform_int_distribution<size_t> pick(0, alphabet.size() - 1);
    int num_errors = 0;
    for (int trial = 0; trial < 200; ++trial) {
      std::string m = text;
      for (int k = 0; k < 3; ++k) {
        const size_t p = pos(rng) % m.size();
        switch (rng() % 3) {
          case 0: m[p] = alphabet[pick(rng)]; break;
          case 1: m.erase(p, 1 + rng() % 8); break;
          default: m.insert(p, 1, alphabet[pick(rng)]);
        }
      }
      WriteBytes(mutated_path, m);
      Reconstruction rec;
      try {
        read(mutated_path, &rec);
      } catch (const Error& e) {
        ++num_errors;
        EXPECT_NE(std::string(e.what()).find(mutated_path), std::string::npos) << e.what();
      }
    }
    EXPECT_GT(num_errors, 0) << name;
  }
}

TEST(BadModelInput, HugeCountsAreRejectedBeforeAllocating) {
  std::string bytes(8, '\xff');  // 2^64-1 cameras
  EXPECT_NE(ErrorOf(ParseCamerasBinary, bytes).find("number of cameras"), std::string::npos);
  EXPECT_NE(ErrorOf(ParseImagesBinary, bytes).find("number of images"), std::string::npos);
  EXPECT_NE(ErrorOf(ParsePoints3DBinary, bytes).find("number of 3D points"), std::string::npos);
}

TEST(BadModelInput, UnknownCameraModelIdNamesFileAndId) {
  TempDir tmp;
  Reconstruction rec;
  rec.AddCamera(Camera::Create(1, CameraModelId::kSimpleRadial, 100, 10, 10));
  WriteCamerasBinary(tmp.File("cameras.bin"), rec);
  std::string bytes = ReadBytes(tmp.File("cameras.bin"));
  bytes[12] = 12;  // SIMPLE_DIVISION (COLMAP 4.x only)
  WriteBytes(tmp.File("cameras.bin"), bytes);
  Reconstruction out;
  try {
    ReadCamerasBinary(tmp.File("cameras.bin"), &out);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(tmp.File("cameras.bin")), std::string::npos) << msg;
    EXPECT_NE(msg.find("unknown camera model id 12"), std::string::npos) << msg;
  }
}

TEST(BadModelInput, MissingFilesAndFolders) {
  TempDir tmp;
  EXPECT_THROW(ReadModel(tmp.File("nope")), Error);
  EXPECT_THROW(ReadModel(tmp.path()), Error);  // empty folder
  Reconstruction rec;
  try {
    ReadImagesBinary(tmp.File("images.bin"), &rec);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(tmp.File("images.bin")), std::string::npos);
  }
}

TEST(BadModelInput, InconsistentModelIsRejected) {
  TempDir tmp;
  Reconstruction rec = testing::MakeSyntheticReconstruction();
  WriteModel(tmp.path(), rec);
  // Drop all points: the images now refer to missing 3D points.
  WriteBytes(tmp.File("points3D.bin"), std::string(8, '\0'));
  try {
    ReadModel(tmp.path());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("inconsistent"), std::string::npos) << e.what();
  }
}

// The binary reader rejects what the text reader does: non-finite points and 2D points, no focal length.
TEST_F(BadBinaryInput, NonFiniteValuesAndNonPositiveFocalLengthsAreRejected) {
  const Reconstruction good = ReadModel(tmp_.path());
  auto rejects = [&](Reconstruction rec, const char* word) {
    TempDir dir;
    WriteModel(dir.path(), rec, ModelFormat::kBinary);
    try {
      ReadModel(dir.path());
      ADD_FAILURE() << "accepted a model with a bad " << word;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  {
    Reconstruction rec = good;
    rec.GetPoint3D(rec.Point3DIds()[0]).xyz.x() = std::numeric_limits<double>::infinity();
    rejects(rec, "non-finite position");
  }
  {
    Reconstruction rec = good;
    rec.GetImage(rec.ImageIds()[0]).points2D[0].xy.y() = std::numeric_limits<double>::quiet_NaN();
    rejects(rec, "non-finite 2D point");
  }
  {
    Reconstruction rec = good;
    Camera& camera = rec.GetCamera(rec.CameraIds()[0]);
    camera.params[GetCameraModelInfo(camera.model_id).focal_idxs[0]] = 0;
    rejects(rec, "focal length");
  }
}

TEST(BadModelInput, BadTextLinesNameFileAndLine) {
  TempDir tmp;
  const std::vector<std::pair<std::string, std::string>> bad_cameras = {
      {"1 SIMPLE_RADIAL 10 10 1 2 3\n", "parameters"},           // too few params
      {"1 SIMPLE_DIVISION 10 10 1 2 3 4\n", "SIMPLE_DIVISION"},  // unknown model
      {"x PINHOLE 10 10 1 2 3 4\n", "CAMERA_ID"},
      {"1 PINHOLE -10 10 1 2 3 4\n", "WIDTH"},
      {"1 PINHOLE 10 10 1 2 3 abc\n", "abc"},
      {"1 PINHOLE 10 10 1 2 3 4\n1 PINHOLE 10 10 1 2 3 4\n", "twice"},
      {"1 PINHOLE 10 10 inf 2 3 4\n", "finite"},          // non-finite values
      {"1 PINHOLE 10 10 1 nan 3 4\n", "finite"},
      {"1 SIMPLE_RADIAL 10 10 1 2 3 -inf\n", "finite"},
      {"1 PINHOLE 10 10 0 2 3 4\n", "focal length"},      // no focal length
      {"1 SIMPLE_PINHOLE 10 10 -5 3 4\n", "focal length"},
      {"1 PINHOLE 10 10 100 -1 3 4\n", "focal length"},
  };
  for (const auto& [text, word] : bad_cameras) {
    WriteBytes(tmp.File("cameras.txt"), "# header\n" + text);
    Reconstruction rec;
    try {
      ReadCamerasText(tmp.File("cameras.txt"), &rec);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("cameras.txt line "), std::string::npos) << msg;
      EXPECT_NE(msg.find(word), std::string::npos) << msg;
    }
  }
  const std::vector<std::string> bad_images = {
      "1 1 0 0 0 0 0 0 1\n\n",                 // no name
      "1 1 0 0 0 0 0 0 1 a b.jpg\n\n",         // name with a space
      "1 0 0 0 0 0 0 0 1 a.jpg\n\n",           // zero quaternion
      "1 1 0 0 0 0 0 0 1 a.jpg\n1 2\n",        // incomplete triple
      "1 1 0 0 0 0 0 0 1 a.jpg\n1 2 -2\n",     // bad point3D id
  };
  for (const std::string& text : bad_images) {
    WriteBytes(tmp.File("images.txt"), text);
    Reconstruction rec;
    EXPECT_THROW(ReadImagesText(tmp.File("images.txt"), &rec), Error) << text;
  }
  // Every pose and 2D point field rejects inf and nan, naming the line.
  const std::vector<std::string> non_finite_images = {
      "1 1 0 0 0 inf 0 0 1 a.jpg\n\n",  "1 1 0 0 0 0 nan 0 1 a.jpg\n\n", "1 1 0 0 0 0 0 -inf 1 a.jpg\n\n",
      "1 nan 0 0 0 0 0 0 1 a.jpg\n\n",  "1 1 0 inf 0 0 0 0 1 a.jpg\n\n",  "1 1 0 0 0 0 0 0 1 a.jpg\nnan 2 -1\n",
      "1 1 0 0 0 0 0 0 1 a.jpg\n1 inf -1\n",
  };
  for (const std::string& text : non_finite_images) {
    WriteBytes(tmp.File("images.txt"), text);
    Reconstruction rec;
    try {
      ReadImagesText(tmp.File("images.txt"), &rec);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("images.txt line "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos) << e.what();
    }
  }
  const std::vector<std::string> bad_points = {
      "1 0 0 0 1 2 3\n",            // no error field
      "1 0 0 0 1 2 256 0.5\n",      // color out of range
      "1 0 0 0 1 2 3 0.5 7\n",      // half a track element
      "0 0 0 0 1 2 3 0.5\n",        // id 0
      "1 inf 0 0 1 2 3 0.5\n",      // non-finite position
      "1 0 nan 0 1 2 3 0.5\n",
      "1 0 0 0 1 2 3 nan\n",        // non-finite error
  };
  for (const std::string& text : bad_points) {
    WriteBytes(tmp.File("points3D.txt"), text);
    Reconstruction rec;
    EXPECT_THROW(ReadPoints3DText(tmp.File("points3D.txt"), &rec), Error) << text;
  }
}

}  // namespace
}  // namespace salientgs
