#include "colmap_ext/io/model_io.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "tests/colmap_ext/io/io_test_utils.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

using testing::ExpectReconstructionsEqual;
using testing::MakeSyntheticReconstruction;
using testing::ReadBytes;
using testing::TempDir;

TEST(ModelIo, SyntheticModelIsConsistent) {
  const Reconstruction rec = MakeSyntheticReconstruction();
  EXPECT_NO_THROW(rec.Verify());
  EXPECT_GT(rec.NumPoints3D(), 10u);
  EXPECT_LT(rec.ComputeMeanReprojectionError(), 0.5);
}

TEST(ModelIo, BinaryRoundTrip) {
  TempDir tmp;
  testing::SyntheticModelOptions options;
  options.all_camera_models = true;
  options.num_cameras = 11;
  options.num_images = 11;
  const Reconstruction rec = MakeSyntheticReconstruction(options);
  WriteModel(tmp.path(), rec, ModelFormat::kBinary);
  const Reconstruction back = ReadModel(tmp.path());
  ExpectReconstructionsEqual(rec, back);
  // Re-writing what we read is byte-identical (file order is kept).
  TempDir tmp2;
  WriteModel(tmp2.path(), back, ModelFormat::kBinary);
  for (const char* name : {"cameras.bin", "images.bin", "points3D.bin"}) {
    EXPECT_EQ(ReadBytes(tmp.File(name)), ReadBytes(tmp2.File(name))) << name;
  }
}

TEST(ModelIo, TextRoundTrip) {
  TempDir tmp;
  testing::SyntheticModelOptions options;
  options.all_camera_models = true;
  options.num_cameras = 11;
  options.num_images = 6;
  const Reconstruction rec = MakeSyntheticReconstruction(options);
  WriteModel(tmp.path(), rec, ModelFormat::kText);
  const Reconstruction back = ReadModelText(tmp.path());
  // 17 significant digits round-trip every double exactly.
  ExpectReconstructionsEqual(rec, back);
  TempDir tmp2;
  WriteModel(tmp2.path(), back, ModelFormat::kText);
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    EXPECT_EQ(ReadBytes(tmp.File(name)), ReadBytes(tmp2.File(name))) << name;
  }
}

TEST(ModelIo, BinaryTextEquivalence) {
  TempDir bin, txt, bin2;
  const Reconstruction rec = MakeSyntheticReconstruction();
  WriteModel(bin.path(), rec, ModelFormat::kBinary);
  WriteModel(txt.path(), ReadModelBinary(bin.path()), ModelFormat::kText);
  WriteModel(bin2.path(), ReadModelText(txt.path()), ModelFormat::kBinary);
  for (const char* name : {"cameras.bin", "images.bin", "points3D.bin"}) {
    EXPECT_EQ(ReadBytes(bin.File(name)), ReadBytes(bin2.File(name))) << name;
  }
}

TEST(ModelIo, BinaryLayoutIsColmaps) {
  // One SIMPLE_RADIAL camera = 8 + 24 + 32 bytes (colmap_interface.md 8.1).
  TempDir tmp;
  Reconstruction rec;
  rec.AddCamera(Camera::Create(7, CameraModelId::kSimpleRadial, 1000, 1024, 769));
  Image image;
  image.image_id = 3;
  image.camera_id = 7;
  image.name = "a.jpg";
  image.points2D.resize(2);
  image.points2D[0].xy = Eigen::Vector2d(1.5, 2.5);
  rec.AddImage(image);
  WriteModel(tmp.path(), rec);
  const std::string cams = ReadBytes(tmp.File("cameras.bin"));
  ASSERT_EQ(cams.size(), 64u);
  EXPECT_EQ(cams[0], 1);                   // uint64 count
  EXPECT_EQ(cams[8], 7);                   // uint32 camera_id
  EXPECT_EQ(cams[12], 2);                  // int32 model id
  const std::string imgs = ReadBytes(tmp.File("images.bin"));
  // count + id + 7 doubles + camera_id + "a.jpg\0" + count + 2 x 24 bytes.
  ASSERT_EQ(imgs.size(), 8u + 4 + 56 + 4 + 6 + 8 + 48);
  EXPECT_EQ(imgs.substr(8 + 4 + 56 + 4, 6), std::string("a.jpg\0", 6));
  // An untriangulated 2D point carries 2^64-1.
  EXPECT_EQ(imgs.substr(imgs.size() - 8), std::string(8, '\xff'));
  const std::string pts = ReadBytes(tmp.File("points3D.bin"));
  EXPECT_EQ(pts, std::string(8, '\0'));
}

TEST(ModelIo, TextHeadersAsColmap) {
  TempDir tmp;
  Reconstruction rec;
  rec.AddCamera(Camera::Create(1, CameraModelId::kSimpleRadial, 1073.2180043180181, 1024, 769));
  rec.GetCamera(1).params[3] = -0.15535213746602394;
  WriteModel(tmp.path(), rec, ModelFormat::kText);
  EXPECT_EQ(ReadBytes(tmp.File("cameras.txt")),
            "# Camera list with one line of data per camera:\n"
            "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
            "# Number of cameras: 1\n"
            "1 SIMPLE_RADIAL 1024 769 1073.2180043180181 512 384.5 -0.15535213746602394\n");
  EXPECT_EQ(ReadBytes(tmp.File("images.txt")),
            "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
            "# Number of images: 0, mean observations per image: 0\n");
  EXPECT_EQ(ReadBytes(tmp.File("points3D.txt")),
            "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: 0, mean track length: 0\n");
}

TEST(ModelIo, ReadsPosesOnlyTextModel) {
  // The shared data's ground truth style: empty 2D point lines, empty points3D.txt.
  TempDir tmp;
  testing::WriteBytes(tmp.File("cameras.txt"), "1 PINHOLE 1536 1024 1379.74 1382.08 760.595 503.655\n");
  testing::WriteBytes(tmp.File("images.txt"),
                      "# comment\n1 0.5718831882072738 -0.6311997286880822 0.39096150051251843 "
                      "0.34883466953124886 -3.48 -1.19 -9.84 1 0000.jpg\n\n"
                      "2 1 0 0 0 0 0 0 1 0001.jpg\n");  // last line 2 missing
  testing::WriteBytes(tmp.File("points3D.txt"), "");
  const Reconstruction rec = ReadModel(tmp.path());
  EXPECT_EQ(rec.NumCameras(), 1u);
  ASSERT_EQ(rec.NumImages(), 2u);
  EXPECT_EQ(rec.GetImage(1).name, "0000.jpg");
  EXPECT_TRUE(rec.GetImage(2).points2D.empty());
  EXPECT_EQ(rec.NumPoints3D(), 0u);
}

TEST(ModelIo, ReadsSharedGroundTruthModels) {
  SKIP_WITHOUT_SHARED_DATA();
  int num_models = 0;
  for (const std::string& scene : {"fountain-P11", "Herz-Jesus-P8", "entry-P10", "nerf-synthetic-lego",
                                   "middlebury-templeSR"}) {
    const std::string gt = JoinPaths(JoinPaths(testing::SharedDataDir(), scene), "gt");
    if (!ExistsDir(gt)) continue;
    const Reconstruction rec = ReadModel(gt);
    EXPECT_GE(rec.NumImages(), 8u) << scene;
    EXPECT_EQ(rec.NumCameras(), 1u) << scene;
    EXPECT_EQ(rec.GetCamera(rec.CameraIds()[0]).model_id, CameraModelId::kPinhole) << scene;
    TempDir tmp;
    WriteModel(tmp.path(), rec, ModelFormat::kBinary);
    ExpectReconstructionsEqual(rec, ReadModelBinary(tmp.path()));
    ++num_models;
  }
  EXPECT_GT(num_models, 0);
}

TEST(ModelIo, ReadModelPrefersBinary) {
  TempDir tmp;
  Reconstruction a = MakeSyntheticReconstruction();
  WriteModel(tmp.path(), a, ModelFormat::kText);
  testing::SyntheticModelOptions options;
  options.num_images = 2;
  WriteModel(tmp.path(), MakeSyntheticReconstruction(options), ModelFormat::kBinary);
  EXPECT_EQ(ReadModel(tmp.path()).NumImages(), 2u);
}

TEST(ModelIo, WriteModelAtomicallyReplacesOnlyOnSuccess) {
  TempDir tmp;
  const std::string dir = tmp.File("sparse/0");
  WriteModelAtomically(dir, MakeSyntheticReconstruction());
  const std::string before = ReadBytes(JoinPaths(dir, "images.bin"));
  // A camera with an unknown model cannot be written: the old model stays.
  Reconstruction bad = MakeSyntheticReconstruction();
  bad.GetCamera(bad.CameraIds()[0]).model_id = static_cast<CameraModelId>(12);
  EXPECT_THROW(WriteModelAtomically(dir, bad), Error);
  EXPECT_EQ(ReadBytes(JoinPaths(dir, "images.bin")), before);
  EXPECT_EQ(ListFileNames(tmp.File("sparse")).size(), 0u);  // no temporary left behind
  // A name with a space cannot be written as text.
  Reconstruction spaced = MakeSyntheticReconstruction();
  spaced.GetImage(spaced.ImageIds()[0]).name = "a b.jpg";
  EXPECT_THROW(WriteModelAtomically(dir, spaced, ModelFormat::kText), Error);
  EXPECT_EQ(ReadBytes(JoinPaths(dir, "images.bin")), before);
}

TEST(Reconstruction, DeleteKeepsOrderAndClearsObservations) {
  Reconstruction rec = MakeSyntheticReconstruction();
  std::vector<point3D_t> ids = rec.Point3DIds();
  const point3D_t victim = ids[3];
  const TrackElement el = rec.GetPoint3D(victim).track[0];
  rec.DeletePoint3D(victim);
  EXPECT_FALSE(rec.ExistsPoint3D(victim));
  EXPECT_FALSE(rec.GetImage(el.image_id).points2D[el.point2D_idx].HasPoint3D());
  ids.erase(ids.begin() + 3);
  EXPECT_EQ(rec.Point3DIds(), ids);
  EXPECT_NO_THROW(rec.Verify());
  // Re-adding the same id appends it once.
  Point3D p;
  EXPECT_EQ(rec.AddPoint3D(p, victim), victim);
  ids.push_back(victim);
  EXPECT_EQ(rec.Point3DIds(), ids);
  EXPECT_THROW(rec.AddPoint3D(p, victim), Error);
  EXPECT_GT(rec.AddPoint3D(p), ids[ids.size() - 2]);
}

TEST(Reconstruction, DeleteImageRemovesItsObservationsAndShortTracks) {
  Reconstruction rec = MakeSyntheticReconstruction();
  const image_t victim = rec.ImageIds()[1];
  const size_t num_images = rec.NumImages();
  rec.DeleteImage(victim);
  EXPECT_FALSE(rec.ExistsImage(victim));
  EXPECT_EQ(rec.NumImages(), num_images - 1);
  EXPECT_EQ(std::count(rec.ImageIds().begin(), rec.ImageIds().end(), victim), 0);
  for (const auto& [id, point] : rec.Points3D()) {
    EXPECT_GE(point.track.size(), 2u);
    for (const TrackElement& e : point.track) EXPECT_NE(e.image_id, victim);
  }
  EXPECT_NO_THROW(rec.Verify());
  EXPECT_THROW(rec.DeleteImage(victim), Error);
}

TEST(Reconstruction, VerifyFindsInconsistencies) {
  Reconstruction rec = MakeSyntheticReconstruction();
  const point3D_t pid = rec.Point3DIds()[0];
  rec.GetPoint3D(pid).track.push_back({rec.ImageIds()[0], 100000});
  EXPECT_THROW(rec.Verify(), Error);
  rec = MakeSyntheticReconstruction();
  rec.GetImage(rec.ImageIds()[0]).camera_id = 99;
  EXPECT_THROW(rec.Verify(), Error);
  rec = MakeSyntheticReconstruction();
  Image& image = rec.GetImage(rec.ImageIds()[0]);
  image.points2D.back().point3D_id = rec.Point3DIds()[0];
  EXPECT_THROW(rec.Verify(), Error);
  EXPECT_EQ(rec.FindImageWithName("nope"), nullptr);
  EXPECT_NE(rec.FindImageWithName(image.name), nullptr);
}

}  // namespace
}  // namespace salientgs
