// PLY (standard 3DGS layout) and checkpoint round trips, and their errors.
#include <gtest/gtest.h>

#include <fstream>
#include <cstring>
#include <random>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "gs_trainer/io/checkpoint.h"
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
}

}  // namespace
}  // namespace salientgs
