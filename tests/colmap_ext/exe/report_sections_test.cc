// The report's building blocks on hand-made inputs: the viewer's splat records,
// the pose-change, per-view and curve sections, CSV columns, bad input.
#include <cmath>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "colmap_ext/exe/report_html.h"
#include "colmap_ext/exe/report_options.h"
#include "colmap_ext/exe/report_sections.h"
#include "colmap_ext/exe/report_viewer.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

float FloatAt(const std::string& bytes, size_t offset) {
  float v;
  std::memcpy(&v, bytes.data() + offset, 4);
  return v;
}

TEST(ReportViewer, EncodesTheSplatRecordsOfTheDotSplatFormat) {
  GaussianParams p;
  p.sh_degree = 1;
  p.Resize(1);
  p.means = {1, -2, 3};
  p.log_scales = {0, std::log(2.f), std::log(0.5f)};
  p.quats = {2, 0, 0, 0};  // unnormalised identity
  p.opacity_logits = {0};   // opacity 0.5
  p.sh[0] = 1.0f / 0.28209479f * 0.25f;  // DC colour 0.75
  p.sh[1] = 0;                           // 0.5
  p.sh[2] = -10;                         // clamped to 0
  const std::string bytes = EncodeSplats(p, 10);
  ASSERT_EQ(bytes.size(), 32u);
  EXPECT_FLOAT_EQ(FloatAt(bytes, 0), 1);
  EXPECT_FLOAT_EQ(FloatAt(bytes, 4), -2);
  EXPECT_FLOAT_EQ(FloatAt(bytes, 8), 3);
  EXPECT_FLOAT_EQ(FloatAt(bytes, 12), 1);
  EXPECT_FLOAT_EQ(FloatAt(bytes, 16), 2);
  EXPECT_FLOAT_EQ(FloatAt(bytes, 20), 0.5);
  const auto u8 = [&](int i) { return static_cast<int>(static_cast<uint8_t>(bytes[i])); };
  EXPECT_EQ(u8(24), 191);  // 0.75 * 255
  EXPECT_EQ(u8(25), 128);
  EXPECT_EQ(u8(26), 0);
  EXPECT_EQ(u8(27), 128);  // opacity 0.5
  EXPECT_EQ(u8(28), 255);  // w = 1 -> 128 + 128, clamped
  EXPECT_EQ(u8(29), 128);
  EXPECT_EQ(u8(30), 128);
  EXPECT_EQ(u8(31), 128);
}

TEST(ReportViewer, CapKeepsTheMostOpaqueAndLargestInTheirOrder) {
  GaussianParams p;
  p.sh_degree = 0;
  p.Resize(4);
  for (int i = 0; i < 4; ++i) p.means[3 * i] = static_cast<float>(i);
  p.opacity_logits = {-5, 5, 5, 5};
  // Gaussian 2 is opaque but tiny; 0 is large but nearly transparent.
  for (int c = 0; c < 3; ++c) p.log_scales[0 * 3 + c] = 1, p.log_scales[2 * 3 + c] = -6;
  const std::string bytes = EncodeSplats(p, 2);
  ASSERT_EQ(bytes.size(), 64u);
  EXPECT_EQ(FloatAt(bytes, 0), 1);   // Gaussian 1, then 3
  EXPECT_EQ(FloatAt(bytes, 32), 3);
}

// Two views; the refined model turns the second by 1 degree and moves its centre.
class PoseChange : public ::testing::Test {
 protected:
  void SetUp() override {
    Reconstruction rec;
    Camera camera;
    camera.camera_id = 1;
    camera.model_id = CameraModelId::kPinhole;
    camera.width = 64;
    camera.height = 48;
    camera.params = {50, 50, 32, 24};
    rec.AddCamera(camera);
    for (int i = 0; i < 3; ++i) {
      Image im;
      im.image_id = i + 1;
      im.camera_id = 1;
      im.name = "v" + std::to_string(i) + ".png";
      im.cam_from_world.translation = Eigen::Vector3d(-i, 0, 4);
      rec.AddImage(im);
    }
    CreateDirIfNotExists(dir_.File("sfm"));
    WriteModel(dir_.File("sfm"), rec);
    Image& moved = rec.GetImage(2);
    moved.cam_from_world.rotation = Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitY());
    moved.cam_from_world.translation.x() -= 0.01;
    CreateDirIfNotExists(dir_.File("refined"));
    WriteModel(dir_.File("refined"), rec);
  }
  testing::TempDir dir_;
};

TEST_F(PoseChange, TablesEachViewsChange) {
  const std::string html = PoseChangeSection(dir_.File("sfm"), dir_.File("refined"), "");
  EXPECT_NE(html.find("<section id=\"pose-change\">"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("<td>v1.png</td><td data-value=\"1\">1.0000</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>v0.png</td><td data-value=\"0\">0.0000</td>"), std::string::npos) << html;
  EXPECT_EQ(html.find("rotation error"), std::string::npos) << "no ground truth given";
  // Against itself as the ground truth, the SfM model has no error.
  const std::string with_gt = PoseChangeSection(dir_.File("sfm"), dir_.File("refined"), dir_.File("sfm"));
  EXPECT_NE(with_gt.find("rotation error SfM"), std::string::npos);
  EXPECT_NE(with_gt.find("median rotation error 0.000&deg; (SfM)"), std::string::npos) << with_gt;
}

TEST(PerView, TablesEveryViewAndShowsTheWorst) {
  testing::TempDir dir;
  CreateDirIfNotExists(dir.File("gs/renders"));
  WriteText(dir.File("gs/metrics.json"),
            R"({"split": "test", "mean_psnr": 21, "mean_ssim": 0.7, "mean_psnr_pose_fit": 22, "views": [
              {"name": "a.jpg", "psnr": 20, "ssim": 0.6, "psnr_pose_fit": 25, "ssim_pose_fit": 0.8},
              {"name": "sub/b.jpg", "psnr": 22, "ssim": 0.8, "psnr_pose_fit": 19, "ssim_pose_fit": 0.7}]})");
  // b's render | photo: the left half black, the right half white.
  Bitmap side{8, 4, 3, std::vector<uint8_t>(8 * 4 * 3, 0)};
  for (int y = 0; y < 4; ++y)
    for (int x = 4; x < 8; ++x)
      for (int c = 0; c < 3; ++c) side.At(x, y, c) = 255;
  WriteBitmap(dir.File("gs/renders/sub_b.png"), side);
  CreateDirIfNotExists(dir.File("files"));
  const std::string html = PerViewSection(dir.File("gs"), dir.File("files"), "files");
  EXPECT_NE(html.find("<td>a.jpg</td><td data-value=\"20\">20.00</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("Worst view: sub/b.jpg (19.00 dB)"), std::string::npos) << "ranked after the fit: " << html;
  const Bitmap error = ReadBitmap(dir.File("files/worst_view_error.png"));
  EXPECT_EQ(error.width, 4);
  EXPECT_EQ(error.At(0, 0, 2), 255) << "full-scale error is white";
  EXPECT_EQ(ReadBitmap(dir.File("files/worst_view_photo.png")).At(0, 0, 0), 255);

  WriteText(dir.File("gs/metrics.json"), "{\"views\": [");
  try {
    PerViewSection(dir.File("gs"), dir.File("files"), "files");
    FAIL() << "a broken metrics.json must be an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.json"), std::string::npos) << e.what();
  }
}

TEST(TrainingCurves, PlotsTheLogsIncludingTheImportanceDiagnostics) {
  testing::TempDir dir;
  WriteText(dir.File("training_log.csv"),
            "iteration,loss,l1,ssim,num_gaussians,seconds,reprojection_error,imp_iteration,imp_mean,imp_p50,"
            "imp_p90,imp_p99,imp_max,imp_above_tau,red_above_tau,ess_birth,ess_relocation,ess_opacity,tv_birth\n"
            "10,0.5,0.4,0.3,100,1,0,,,,,,,,,,,,\n"
            "20,0.4,0.3,0.4,120,2,0,15,3,1,8,20,40,0.2,0.1,0.5,0.6,0.7,0.05\n"
            "30,0.3,0.2,0.5,150,3,0,25,4,2,9,30,50,0.3,0.1,0.4,0.5,0.6,0.06\n");
  std::string html = TrainingCurvesSection(dir.path());
  EXPECT_NE(html.find("Gaussians"), std::string::npos);
  EXPECT_NE(html.find("importance score (0-100)"), std::string::npos);
  EXPECT_NE(html.find("TV(birth, vanilla)"), std::string::npos);
  EXPECT_EQ(html.find("BA reprojection"), std::string::npos) << "no BA term: no plot";
  EXPECT_EQ(html.find("held-out PSNR (dB)"), std::string::npos);
  EXPECT_NE(html.find("--GsTrain.eval_every"), std::string::npos) << "says how to get the PSNR curve";
  WriteText(dir.File("eval_log.csv"), "iteration,num_gaussians,seconds,mean_psnr\n10,100,1,15\n20,120,2,18\n");
  html = TrainingCurvesSection(dir.path());
  EXPECT_NE(html.find("held-out PSNR (dB)"), std::string::npos);
  EXPECT_EQ(TrainingCurvesSection(dir.File("absent")), "");
}

TEST(ReportHtml, CsvColumnsKeepEmptyCellsAsNan) {
  testing::TempDir dir;
  WriteText(dir.File("a.csv"), "x,y\n1,\n2,5\n");
  const CsvColumns csv = ReadCsvColumns(dir.File("a.csv"));
  ASSERT_EQ(csv.at("y").size(), 2u);
  EXPECT_TRUE(std::isnan(csv.at("y")[0]));
  const PlotSeries s = CsvSeries(csv, "x", "y", "y");
  ASSERT_EQ(s.xy.size(), 1u);
  EXPECT_EQ(s.xy[0], std::make_pair(2.0, 5.0));
  EXPECT_EQ(LinePlotSvg("t", "x", {s}), "") << "one point is no curve";
}

TEST(ReportOptionsTest, MissingModelsAreOptionErrors) {
  ReportOptions o;
  EXPECT_TRUE(o.Check());
  o.gt_path = "/nonexistent/gt";
  EXPECT_FALSE(o.Check());
  o.gt_path.clear();
  o.compare_model = "/nonexistent/model";
  EXPECT_FALSE(o.Check());
  o.compare_model.clear();
  o.viewer_max_splats = 0;
  EXPECT_FALSE(o.Check());
}

}  // namespace
}  // namespace salientgs
