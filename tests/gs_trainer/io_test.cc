// PLY (standard 3DGS layout) and checkpoint round trips, and their errors.
#include <gtest/gtest.h>

#include <fstream>
#include <cstring>
#include <random>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "gs_trainer/io/checkpoint.h"
#include "gs_trainer/train/metrics.h"
#include "gs_trainer/io/ply_io.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

GaussianParams RandomParams(int n, int degree) {
  std::mt19937 rng(2);
  std::normal_distribution<float> g;
  GaussianParams p;
  p.sh_degree = degree;
  p.Resize(n);
  for (auto* v : {&p.means, &p.log_scales, &p.quats, &p.opacity_logits, &p.sh})
    for (float& x : *v) x = g(rng);
  return p;
}

TEST(Ply, RoundTripIsBitExactWith62Properties) {
  testing::TempDir dir;
  const GaussianParams p = RandomParams(37, 3);
  const std::string path = dir.File("point_cloud.ply");
  WriteGaussianPly(path, p);
  const std::string text = ReadTextFile(path);
  const std::string header = text.substr(0, text.find("end_header"));
  size_t props = 0;
  for (size_t pos = 0; (pos = header.find("property float", pos)) != std::string::npos; ++pos) ++props;
  EXPECT_EQ(props, 62u);
  EXPECT_NE(header.find("element vertex 37"), std::string::npos);
  EXPECT_LT(header.find("f_rest_44"), header.find("property float opacity"));
  const GaussianParams q = ReadGaussianPly(path);
  EXPECT_EQ(q.sh_degree, 3);
  EXPECT_EQ(p.means, q.means);
  EXPECT_EQ(p.log_scales, q.log_scales);
  EXPECT_EQ(p.quats, q.quats);
  EXPECT_EQ(p.opacity_logits, q.opacity_logits);
  EXPECT_EQ(p.sh, q.sh);
}

TEST(Ply, RestCoefficientsAreChannelMajor) {
  testing::TempDir dir;
  GaussianParams p = RandomParams(1, 3);
  const int K = p.K();
  for (int k = 1; k < K; ++k)
    for (int c = 0; c < 3; ++c) p.sh[k * 3 + c] = static_cast<float>(100 * c + k);
  WriteGaussianPly(dir.File("a.ply"), p);
  const std::string text = ReadTextFile(dir.File("a.ply"));
  const size_t data = text.find("end_header\n") + 11;
  float row[62];
  std::memcpy(row, text.data() + data, sizeof(row));
  EXPECT_EQ(row[9], 1.f);          // f_rest_0 = R, basis 1
  EXPECT_EQ(row[9 + 14], 15.f);    // f_rest_14 = R, basis 15
  EXPECT_EQ(row[9 + 15], 101.f);   // f_rest_15 = G, basis 1
  EXPECT_EQ(row[9 + 44], 215.f);   // f_rest_44 = B, basis 15
}

TEST(Ply, LowerDegreesAndErrors) {
  testing::TempDir dir;
  const GaussianParams p = RandomParams(5, 1);
  WriteGaussianPly(dir.File("d1.ply"), p);
  EXPECT_EQ(ReadGaussianPly(dir.File("d1.ply")).sh_degree, 1);
  EXPECT_THROW(ReadGaussianPly(dir.File("missing.ply")), Error);
  {
    std::ofstream f(dir.File("bad.ply"));
    f << "not a ply\n";
  }
  EXPECT_THROW(ReadGaussianPly(dir.File("bad.ply")), Error);
  const std::string good = ReadTextFile(dir.File("d1.ply"));
  {
    std::ofstream f(dir.File("short.ply"), std::ios::binary);
    f << good.substr(0, good.size() - 10);
  }
  EXPECT_THROW(ReadGaussianPly(dir.File("short.ply")), Error);
}

TEST(Checkpoint, RoundTrip) {
  testing::TempDir dir;
  TrainingCheckpoint c;
  c.iteration = 1234;
  c.num_train_views = 7;
  c.params = RandomParams(9, 3);
  c.optimizer.m = RandomParams(9, 3);
  c.optimizer.v = RandomParams(9, 3);
  c.optimizer.steps = {1, 2, 3, 4, 5, 6};
  c.rng_state = "1 2 3 rng";
  c.image_order = {3, 1, 2};
  c.order_position = 2;
  c.pose_state = {2, 0.5, -1};
  c.intrinsics_state = {1, 0.25, 3};
  WriteCheckpoint(dir.File("checkpoint"), c);
  const TrainingCheckpoint d = ReadCheckpoint(dir.File("checkpoint"));
  EXPECT_EQ(d.iteration, 1234);
  EXPECT_EQ(d.num_train_views, 7);
  EXPECT_EQ(d.params.sh, c.params.sh);
  EXPECT_EQ(d.optimizer.v.means, c.optimizer.v.means);
  EXPECT_EQ(d.optimizer.steps, c.optimizer.steps);
  EXPECT_EQ(d.rng_state, c.rng_state);
  EXPECT_EQ(d.image_order, c.image_order);
  EXPECT_EQ(d.order_position, 2);
  EXPECT_EQ(d.pose_state, c.pose_state);
  EXPECT_EQ(d.intrinsics_state, c.intrinsics_state);
  const std::string bytes = ReadTextFile(dir.File("checkpoint"));
  {
    std::ofstream f(dir.File("truncated"), std::ios::binary);
    f << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_THROW(ReadCheckpoint(dir.File("truncated")), Error);
  EXPECT_THROW(ReadCheckpoint(dir.File("nothing")), Error);
  // Every truncation and trailing garbage is an error, from memory too.
  for (size_t cut : {size_t(0), size_t(7), size_t(8), size_t(12), bytes.size() - 1}) {
    EXPECT_THROW(ParseCheckpoint(bytes.substr(0, cut), "cut"), Error) << cut;
  }
  EXPECT_THROW(ParseCheckpoint(bytes + "x", "longer"), Error);
  EXPECT_EQ(ParseCheckpoint(bytes, "memory").iteration, 1234);
  // A corrupt block count (the first parameter block, right after the header and the SH degree) is
  // an error against the bytes left, not a 2^60-element allocation.
  std::string huge = bytes;
  const uint64_t count = uint64_t(1) << 60;
  std::memcpy(&huge[8 + 4 + 4 + 4], &count, sizeof(count));
  EXPECT_THROW(ParseCheckpoint(huge, "huge"), Error);
}

TEST(MetricsJson, ReaderTakesWhatTheWriterWritesAndIgnoresWrongTypes) {
  testing::TempDir dir;
  TrainingReport r;
  r.device = "cpu";
  r.split = "test";
  r.iterations = 30;
  r.num_gaussians = 1234;
  r.views = {{"a.png", 20.5, 0.8, 21.0, 0.81, 0.1, 0.01}, {"b.png", 22.5, 0.9, 23.0, 0.91, 0.2, 0.02}};
  r.poses.enabled = true;
  r.poses.num_views = 7;
  WriteMetricsJson(dir.File("metrics.json"), r);
  const TrainingReport back = ReadMetricsJson(dir.File("metrics.json"));
  EXPECT_EQ(back.split, "test");
  EXPECT_EQ(back.num_gaussians, 1234);
  ASSERT_EQ(back.views.size(), 2u);
  EXPECT_EQ(back.views[1].name, "b.png");
  EXPECT_DOUBLE_EQ(back.MeanPsnr(), r.MeanPsnr());
  EXPECT_DOUBLE_EQ(back.MeanPsnrPoseFit(), r.MeanPsnrPoseFit());
  EXPECT_TRUE(back.poses.enabled);
  // Wrong types and absent fields take the defaults; only non-JSON is an error.
  const TrainingReport odd = ParseMetricsJson(
      R"({"split": 5, "num_gaussians": "many", "iterations": 1e300, "views": [3, {"name": 7, "psnr": null}],
          "pose_refinement": {"enabled": "yes"}})",
      "odd");
  EXPECT_EQ(odd.split, "");
  EXPECT_EQ(odd.num_gaussians, 0);
  EXPECT_EQ(odd.iterations, 0);  // out of range: the default
  ASSERT_EQ(odd.views.size(), 1u);
  EXPECT_EQ(odd.views[0].psnr, 0.0);
  EXPECT_FALSE(odd.poses.enabled);
  EXPECT_THROW(ParseMetricsJson("{\"mean_psnr\": inf}", "bad"), Error);  // not JSON: what we used to write
  EXPECT_THROW(ParseMetricsJson("[1, 2]", "array"), Error);
  EXPECT_THROW(ReadMetricsJson(dir.File("none.json")), Error);
}

}  // namespace
}  // namespace salientgs
