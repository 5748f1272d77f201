// Cross-checks against the real COLMAP 3.8 binary: it reads our database and
// models, and we read what it writes. Skipped when COLMAP is absent.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <regex>

#include "colmap_ext/io/database.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/file.h"
#include "tests/colmap_ext/io/io_test_utils.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

using testing::ReadBytes;
using testing::RunColmapForTest;
using testing::TempDir;

// "Points: 123" style lines of model_analyzer.
double AnalyzerValue(const std::string& log, const std::string& key) {
  const std::regex re(key + R"(:\s*([-0-9.eE+]+))");
  std::smatch m;
  if (!std::regex_search(log, m, re)) {
    ADD_FAILURE() << "model_analyzer printed no '" << key << "':\n" << log;
    return -1;
  }
  return std::stod(m[1]);
}

void ExpectAnalyzerAgrees(const std::string& model_dir, const Reconstruction& rec) {
  const std::string log = RunColmapForTest("model_analyzer", {"--path", model_dir});
  EXPECT_EQ(AnalyzerValue(log, "Cameras"), rec.NumCameras());
  EXPECT_EQ(AnalyzerValue(log, "Images"), rec.NumImages());
  EXPECT_EQ(AnalyzerValue(log, "Registered images"), rec.NumImages());
  EXPECT_EQ(AnalyzerValue(log, "Points"), rec.NumPoints3D());
  EXPECT_EQ(AnalyzerValue(log, "Observations"), rec.ComputeNumObservations());
  double mean_error = 0;  // COLMAP prints the mean of the per-point error fields
  for (const auto& [id, p] : rec.Points3D()) mean_error += p.error;
  if (rec.NumPoints3D() > 0) mean_error /= rec.NumPoints3D();
  EXPECT_NEAR(AnalyzerValue(log, "Mean reprojection error"), mean_error, 1e-3);
}

TEST(ColmapCompat, ColmapReadsOurModelsAndWritesTheSameText) {
  SKIP_WITHOUT_COLMAP();
  TempDir tmp;
  testing::SyntheticModelOptions options;
  options.all_camera_models = true;  // all eleven models through COLMAP's reader
  options.num_cameras = 11;
  options.num_images = 11;
  options.num_points = 40;
  const Reconstruction rec = testing::MakeSyntheticReconstruction(options);
  const std::string bin = tmp.File("bin"), txt = tmp.File("colmap_txt"), ours = tmp.File("our_txt");
  WriteModel(bin, rec, ModelFormat::kBinary);
  WriteModel(ours, rec, ModelFormat::kText);
  ExpectAnalyzerAgrees(bin, rec);
  CreateDirIfNotExists(txt);
  RunColmapForTest("model_converter", {"--input_path", bin, "--output_path", txt, "--output_type", "TXT"});
  // COLMAP writes records in hash-map order, so compare parsed models, and
  // compare bytes of the records after sorting lines.
  const Reconstruction back = ReadModelText(txt);
  EXPECT_EQ(back.NumCameras(), rec.NumCameras());
  EXPECT_EQ(back.NumImages(), rec.NumImages());
  EXPECT_EQ(back.NumPoints3D(), rec.NumPoints3D());
  for (const auto& [id, image] : rec.Images()) {
    const Image& b = back.GetImage(id);
    EXPECT_EQ(b.name, image.name);
    EXPECT_TRUE(b.cam_from_world.rotation.coeffs().isApprox(image.cam_from_world.rotation.coeffs(), 1e-15));
    ASSERT_EQ(b.points2D.size(), image.points2D.size());
  }
  for (const auto& [id, cam] : rec.Cameras()) EXPECT_EQ(back.GetCamera(id).params, cam.params);
  // Same text as ours up to record order. (images.txt is compared above with a
  // 1e-15 quaternion tolerance: COLMAP re-normalises our in-memory unit
  // quaternions, which can move their last bit.)
  for (const char* name : {"cameras.txt", "points3D.txt"}) {
    EXPECT_EQ(testing::SortedLines(ReadBytes(JoinPaths(txt, name))),
              testing::SortedLines(ReadBytes(JoinPaths(ours, name))))
        << name;
  }
  // And back to binary by COLMAP: identical to ours up to record order.
  const std::string bin2 = tmp.File("colmap_bin");
  CreateDirIfNotExists(bin2);
  RunColmapForTest("model_converter", {"--input_path", txt, "--output_path", bin2, "--output_type", "BIN"});
  testing::ExpectReconstructionsEqual(ReadModelText(txt), ReadModelBinary(bin2), /*ignore_order=*/true);
}

// A three-view scene whose keypoints are exact projections: COLMAP verifies
// our matches, then triangulates our posed model; we read both results.
// Param: true = the database is made by `colmap database_creator` and filled
// by us; false = we create it from scratch.
class ColmapPipeline : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_COLMAP();
    testing::SyntheticModelOptions options;
    options.num_cameras = 1;
    options.num_images = 3;
    options.num_points = 200;
    options.num_untriangulated = 0;
    truth_ = testing::MakeSyntheticReconstruction(options);
  }
  Reconstruction truth_;
  TempDir tmp_;
};

TEST_P(ColmapPipeline, VerifiesOurMatchesAndTriangulatesOurModel) {
  SKIP_WITHOUT_COLMAP();
  const std::string db_path = tmp_.File("database.db");
  const bool colmap_created = GetParam();
  if (colmap_created) RunColmapForTest("database_creator", {"--database_path", db_path});
  const std::vector<image_t> ids = truth_.ImageIds();
  {
    Database db(db_path, /*create=*/!colmap_created);
    Camera cam = truth_.GetCamera(truth_.CameraIds()[0]);
    cam.has_prior_focal_length = true;
    db.WriteCamera(cam, true);
    std::mt19937 rng(5);
    for (const image_t id : ids) {
      const Image& image = truth_.GetImage(id);
      db.WriteImage(image, true);
      FeatureKeypoints kps(image.points2D.size());
      for (size_t k = 0; k < kps.size(); ++k) {
        kps[k].x = static_cast<float>(image.points2D[k].xy.x());
        kps[k].y = static_cast<float>(image.points2D[k].xy.y());
      }
      db.WriteKeypoints(id, kps);
      FeatureDescriptors desc(kps.size(), 128);
      for (int i = 0; i < desc.size(); ++i) desc.data()[i] = static_cast<uint8_t>(rng() % 64);
      db.WriteDescriptors(id, desc);
    }
    // Putative matches from the known tracks; one pair given larger-id-first.
    for (size_t a = 0; a < ids.size(); ++a) {
      for (size_t b = a + 1; b < ids.size(); ++b) {
        FeatureMatches matches;
        for (const auto& [pid, point] : truth_.Points3D()) {
          int ia = -1, ib = -1;
          for (const TrackElement& el : point.track) {
            if (el.image_id == ids[a]) ia = el.point2D_idx;
            if (el.image_id == ids[b]) ib = el.point2D_idx;
          }
          if (ia >= 0 && ib >= 0) matches.push_back({static_cast<point2D_t>(ia), static_cast<point2D_t>(ib)});
        }
        db.WriteMatches(ids[a], ids[b], matches);
      }
    }
  }
  std::ofstream(tmp_.File("pairs.txt")) << truth_.GetImage(ids[0]).name << " " << truth_.GetImage(ids[1]).name
                                        << "\n" << truth_.GetImage(ids[2]).name << " "
                                        << truth_.GetImage(ids[0]).name << "\n"
                                        << truth_.GetImage(ids[1]).name << " " << truth_.GetImage(ids[2]).name << "\n";
  RunColmapForTest("matches_importer", {"--database_path", db_path, "--match_list_path", tmp_.File("pairs.txt"),
                                        "--match_type", "pairs", "--SiftMatching.min_num_inliers", "15"});
  Database db(db_path, false);
  EXPECT_EQ(db.NumVerifiedPairs(), 3u);
  for (size_t a = 0; a < ids.size(); ++a) {
    for (size_t b = 0; b < ids.size(); ++b) {
      if (a == b) continue;
      // Read in both orders: the swap rule applied to COLMAP's own rows.
      const TwoViewGeometry g = db.ReadTwoViewGeometry(ids[a], ids[b]);
      EXPECT_EQ(g.config, TwoViewGeometryConfig::kCalibrated) << ids[a] << "-" << ids[b];
      const FeatureMatches putative = db.ReadMatches(ids[a], ids[b]);
      EXPECT_GT(g.inlier_matches.size(), putative.size() * 9 / 10);
      const FeatureKeypoints k1 = db.ReadKeypoints(ids[a]), k2 = db.ReadKeypoints(ids[b]);
      double max_epi = 0;
      for (const FeatureMatch& m : g.inlier_matches) {
        const Eigen::Vector3d x1(k1[m.point2D_idx1].x, k1[m.point2D_idx1].y, 1);
        const Eigen::Vector3d x2(k2[m.point2D_idx2].x, k2[m.point2D_idx2].y, 1);
        const Eigen::Vector3d line = g.F * x1;
        max_epi = std::max(max_epi, std::abs(x2.dot(line)) / line.head<2>().norm());
      }
      EXPECT_LT(max_epi, 4.0) << "x2^T F x1 in pixels, pair " << ids[a] << "-" << ids[b];
      // E matches the true relative pose up to scale: E ~ [t]x R for cam2_from_cam1.
      const Rigid3d rel = truth_.GetImage(ids[b]).cam_from_world * truth_.GetImage(ids[a]).cam_from_world.Inverse();
      Eigen::Matrix3d tx;
      const Eigen::Vector3d t = rel.translation.normalized();
      tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
      const Eigen::Matrix3d E_true = tx * rel.rotation.toRotationMatrix();
      const Eigen::Matrix3d E = g.E / g.E.norm() * E_true.norm();
      EXPECT_LT(std::min((E - E_true).norm(), (E + E_true).norm()), 0.05 * E_true.norm());
    }
  }
  db.Close();

  // Triangulate our posed model (no points) with COLMAP, read its output.
  Reconstruction posed = truth_;
  for (const point3D_t pid : std::vector<point3D_t>(posed.Point3DIds())) posed.DeletePoint3D(pid);
  posed.GetCamera(posed.CameraIds()[0]).has_prior_focal_length = true;
  const std::string in = tmp_.File("posed"), out = tmp_.File("triangulated");
  WriteModel(in, posed, ModelFormat::kBinary);
  CreateDirIfNotExists(out);
  CreateDirIfNotExists(tmp_.File("images"));
  RunColmapForTest("point_triangulator", {"--database_path", db_path, "--image_path", tmp_.File("images"),
                                          "--input_path", in, "--output_path", out});
  const Reconstruction tri = ReadModel(out);
  EXPECT_EQ(tri.NumImages(), 3u);
  EXPECT_GT(tri.NumPoints3D(), truth_.NumPoints3D() * 8 / 10);
  size_t num_close = 0;
  for (const auto& [pid, point] : tri.Points3D()) {
    // Map back to the true point through the first observation.
    const TrackElement& el = point.track[0];
    const point3D_t true_id = truth_.GetImage(el.image_id).points2D[el.point2D_idx].point3D_id;
    ASSERT_NE(true_id, kInvalidPoint3DId);
    if ((truth_.GetPoint3D(true_id).xyz - point.xyz).norm() < 0.05) ++num_close;
  }
  EXPECT_GT(num_close, tri.NumPoints3D() * 9 / 10);
  ExpectAnalyzerAgrees(out, tri);
  // Our re-write of COLMAP's files is byte-identical.
  const std::string rewritten = tmp_.File("rewritten");
  WriteModel(rewritten, tri, ModelFormat::kBinary);
  for (const char* name : {"cameras.bin", "images.bin", "points3D.bin"}) {
    EXPECT_EQ(ReadBytes(JoinPaths(out, name)), ReadBytes(JoinPaths(rewritten, name))) << name;
  }
  // And COLMAP's text conversion equals ours byte for byte, up to record order
  // (COLMAP iterates hash maps; we keep the file order).
  const std::string colmap_txt = tmp_.File("colmap_txt"), our_txt = tmp_.File("our_txt");
  CreateDirIfNotExists(colmap_txt);
  RunColmapForTest("model_converter", {"--input_path", out, "--output_path", colmap_txt, "--output_type", "TXT"});
  WriteModel(our_txt, tri, ModelFormat::kText);
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    EXPECT_EQ(testing::SortedLines(ReadBytes(JoinPaths(colmap_txt, name))),
              testing::SortedLines(ReadBytes(JoinPaths(our_txt, name))))
        << name;
  }
}

INSTANTIATE_TEST_SUITE_P(DatabaseCreator, ColmapPipeline, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "ColmapCreated" : "OurSchema";
                         });

}  // namespace
}  // namespace salientgs
