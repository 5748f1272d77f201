// CPU (double precision, the specification) vs CUDA backend parity for every kernel family as
// the trainer drives it: projection + SH + binning + compositing forward, their backward with the
// view-matrix gradient, L1 + SSIM + regularisers (TrainStep), fused Adam, SGLD noise, population
// updates and the NaN guard. Skipped without a GPU.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "colmap_ext/util/logging.h"
#include "cuda/include/gs_cuda/device.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/render/cpu/adam.h"
#include "gs_trainer/strategy/importance_scores.h"
#include "tests/cuda/parity_scene.h"

namespace salientgs {
namespace {

using testing::MakeParityCamera;
using testing::MakeParityScene;
using testing::MaxAbsDiff;
using testing::FractionAbove;
using testing::RandomVector;
using testing::RelL2;

#define SKIP_WITHOUT_GPU() \
  if (!cuda::DeviceAvailable()) GTEST_SKIP() << "no CUDA device: " << cuda::DeviceDescription()

struct BackendPair {
  std::unique_ptr<Backend> cpu = CreateCpuBackend(/*double_precision=*/true);
  std::unique_ptr<Backend> gpu = CreateCudaBackend();
  void Initialize(const GaussianParams& p, int64_t capacity) {
    cpu->Initialize(p, capacity);
    gpu->Initialize(p, capacity);
  }
};

class RenderParity : public ::testing::TestWithParam<int> {};

TEST_P(RenderParity, ForwardAndBackwardMatchCpu) {
  SKIP_WITHOUT_GPU();
  const int degree = GetParam();
  BackendPair b;
  const GaussianParams scene = MakeParityScene(400, 3, 11 + degree);
  b.Initialize(scene, 400);
  const RenderCamera cam = MakeParityCamera();
  const std::array<float, 3> bg = {0.1f, 0.3f, 0.6f};

  RenderOutput ref, out;
  b.cpu->Render(cam, degree, bg, &ref);
  b.gpu->Render(cam, degree, bg, &out);
  ASSERT_GT(ref.num_visible, 300);
  EXPECT_NEAR(out.num_visible, ref.num_visible, 1);
  // fp32 (with __expf) vs fp64: nearly every pixel within 1e-4. A pixel where a Gaussian sits on
  // the 1/255 alpha skip or the 1e-4 transmittance stop may flip that switch (design doc 5.5):
  // such a flip moves the pixel by at most about 1/255, and must stay rare.
  EXPECT_LE(testing::FractionAbove(out.rgb, ref.rgb, 1e-4), 1e-3);
  EXPECT_LE(testing::FractionAbove(out.alpha, ref.alpha, 1e-4), 1e-3);
  EXPECT_LE(MaxAbsDiff(out.rgb, ref.rgb), 5e-3);
  EXPECT_LE(MaxAbsDiff(out.alpha, ref.alpha), 5e-3);
  EXPECT_LE(RelL2(out.rgb, ref.rgb), 1e-5);

  const size_t np = static_cast<size_t>(cam.width) * cam.height;
  const std::vector<float> v_rgb = RandomVector(np * 3, 1.f, 5), v_alpha = RandomVector(np, 0.5f, 6);
  b.cpu->RenderBackward(cam, degree, bg, v_rgb.data(), v_alpha.data());
  b.gpu->RenderBackward(cam, degree, bg, v_rgb.data(), v_alpha.data());
  GaussianParams g_ref, g_out;
  b.cpu->ReadGradients(&g_ref);
  b.gpu->ReadGradients(&g_out);
  if (degree == 0) {
    // No SH rest gradient at degree 0; compare the DC part through the whole block.
    ASSERT_EQ(g_out.sh.size(), g_ref.sh.size());
  }
  testing::ExpectGradientsClose(g_out, g_ref, 2e-3, "RenderBackward degree " + std::to_string(degree));
  const CameraGradient cg_ref = b.cpu->ReadCameraGradient(), cg_out = b.gpu->ReadCameraGradient();
  const std::array<float, 16>&vw_ref = cg_ref.viewmat, &vw_out = cg_out.viewmat;
  const std::vector<float> a(vw_out.begin(), vw_out.end()), r(vw_ref.begin(), vw_ref.end());
  EXPECT_LE(RelL2(a, r), 2e-3) << "view-matrix gradient";
  for (int k = 12; k < 16; ++k) EXPECT_EQ(vw_out[k], 0.f);
  const std::vector<float> ka(cg_out.intrinsics.begin(), cg_out.intrinsics.end()),
      kr(cg_ref.intrinsics.begin(), cg_ref.intrinsics.end());
  float largest_k = 0.f;
  for (float g : kr) largest_k = std::max(largest_k, std::abs(g));
  EXPECT_GT(largest_k, 0.f);
  EXPECT_LE(RelL2(ka, kr), 2e-3) << "intrinsics gradient";
  RecordProperty("device", cuda::DeviceDescription());
}

INSTANTIATE_TEST_SUITE_P(ShDegrees, RenderParity, ::testing::Values(0, 1, 2, 3));

TEST(CudaBackendParity, TrainStepLossAndGradientsMatchCpu) {
  SKIP_WITHOUT_GPU();
  BackendPair b;
  const GaussianParams scene = MakeParityScene(500, 3, 21);
  b.Initialize(scene, 600);
  const RenderCamera cam = MakeParityCamera();
  // The target: the same scene rendered with perturbed colours, so the loss is neither 0 nor 1.
  GaussianParams other = MakeParityScene(500, 3, 22);
  auto tgt_backend = CreateCpuBackend(false);
  tgt_backend->Initialize(other, 500);
  RenderOutput target;
  tgt_backend->Render(cam, 3, {1.f, 1.f, 1.f}, &target);
  for (Backend* be : {b.cpu.get(), b.gpu.get()}) be->SetTrainingImages({cam}, {target.rgb.data()});

  TrainStepConfig cfg;
  cfg.image_index = 0;
  cfg.sh_degree = 2;
  cfg.background = {1.f, 1.f, 1.f};
  b.cpu->TrainStep(cfg);
  b.gpu->TrainStep(cfg);
  const StepStats s_ref = b.cpu->LastStepStats(), s_out = b.gpu->LastStepStats();
  EXPECT_NEAR(s_out.l1, s_ref.l1, 1e-5 * std::abs(s_ref.l1) + 1e-7);
  EXPECT_NEAR(s_out.ssim, s_ref.ssim, 1e-5);
  EXPECT_NEAR(s_out.loss, s_ref.loss, 1e-5);
  GaussianParams g_ref, g_out;
  b.cpu->ReadGradients(&g_ref);
  b.gpu->ReadGradients(&g_out);
  testing::ExpectGradientsClose(g_out, g_ref, 2e-3, "TrainStep");
  // Bands above the active degree get exactly zero gradient.
  for (size_t i = 0; i < g_out.Size(); ++i)
    for (int k = 9; k < 16; ++k)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(g_out.sh[(i * 16 + k) * 3 + c], 0.f);
}

TEST(CudaBackendParity, AdamStepFollowsTheCpuFormula) {
  SKIP_WITHOUT_GPU();
  // Adam normalises the gradient, so tiny fp32-vs-fp64 gradient differences near zero would flip
  // signs: apply the CPU formula (cpu/adam.h, the spec) to the GPU's own gradients instead.
  auto gpu = CreateCudaBackend();
  const GaussianParams scene = MakeParityScene(300, 3, 31);
  gpu->Initialize(scene, 300);
  const RenderCamera cam = MakeParityCamera();
  const std::vector<float> target = RandomVector(static_cast<size_t>(cam.width) * cam.height * 3, 0.2f, 3);
  gpu->SetTrainingImages({cam}, {target.data()});
  TrainStepConfig cfg;
  cfg.sh_degree = 3;
  AdamConfig adam;
  adam.lr = {1e-3f, 2e-3f, 3e-4f, 5e-2f, 5e-3f, 1e-3f};
  GaussianParams p = scene;
  OptimizerState st;
  st.m = scene;
  st.v = scene;
  for (auto* b : {&st.m, &st.v})
    for (auto* v : {&b->means, &b->log_scales, &b->quats, &b->opacity_logits, &b->sh}) v->assign(v->size(), 0.f);
  for (int it = 1; it <= 3; ++it) {
    gpu->TrainStep(cfg);
    GaussianParams g;
    gpu->ReadGradients(&g);
    gpu->AdamStep(adam);
    auto s = [&](ParamGroup grp) {
      return cpu::AdamScalars::Make(adam.lr[static_cast<int>(grp)], adam.beta1, adam.beta2, adam.eps, it);
    };
    auto upd = [&](std::vector<float>& x, std::vector<float>& gr, std::vector<float>& m, std::vector<float>& v,
                   ParamGroup grp) {
      const cpu::AdamScalars a = s(grp);
      cpu::AdamUpdate(x.data(), gr.data(), m.data(), v.data(), static_cast<int64_t>(x.size()),
                      [&](int64_t) -> const cpu::AdamScalars& { return a; });
    };
    upd(p.means, g.means, st.m.means, st.v.means, ParamGroup::kMeans);
    upd(p.log_scales, g.log_scales, st.m.log_scales, st.v.log_scales, ParamGroup::kLogScales);
    upd(p.quats, g.quats, st.m.quats, st.v.quats, ParamGroup::kQuats);
    upd(p.opacity_logits, g.opacity_logits, st.m.opacity_logits, st.v.opacity_logits, ParamGroup::kOpacity);
    const cpu::AdamScalars dc = s(ParamGroup::kShDc), rest = s(ParamGroup::kShRest);
    cpu::AdamUpdate(p.sh.data(), g.sh.data(), st.m.sh.data(), st.v.sh.data(), static_cast<int64_t>(p.sh.size()),
                    [&](int64_t j) -> const cpu::AdamScalars& { return (j / 3) % 16 == 0 ? dc : rest; });
    GaussianParams q;
    gpu->ReadParameters(&q);
    EXPECT_LE(MaxAbsDiff(q.means, p.means), 2e-6) << it;  // |means| ~ 5: 1-2 ulp
    EXPECT_LE(MaxAbsDiff(q.log_scales, p.log_scales), 1e-6) << it;
    EXPECT_LE(MaxAbsDiff(q.quats, p.quats), 1e-6) << it;
    EXPECT_LE(MaxAbsDiff(q.opacity_logits, p.opacity_logits), 1e-6) << it;
    EXPECT_LE(MaxAbsDiff(q.sh, p.sh), 1e-6) << it;
    p = q;  // continue from the GPU state so rounding does not accumulate
  }
  OptimizerState gst;
  gpu->ReadOptimizerState(&gst);
  EXPECT_EQ(gst.steps[0], 3);
  EXPECT_LE(RelL2(gst.v.sh, st.v.sh), 1e-5);
}

TEST(CudaBackendParity, PositionNoiseIsTheSameGenerator) {
  SKIP_WITHOUT_GPU();
  BackendPair b;
  GaussianParams scene = MakeParityScene(2000, 1, 41);
  for (size_t i = 0; i < scene.Size(); ++i) scene.opacity_logits[i] = -6.f + 0.004f * i;  // gate from ~0.5 down
  b.Initialize(scene, 2000);
  NoiseConfig nc;
  nc.scale = 50.f;
  nc.seed = 1234;
  nc.counter = 77;
  b.cpu->AddPositionNoise(nc);
  b.gpu->AddPositionNoise(nc);
  GaussianParams p_ref, p_out;
  b.cpu->ReadParameters(&p_ref);
  b.gpu->ReadParameters(&p_out);
  std::vector<float> d_ref(p_ref.means.size()), d_out(p_out.means.size());
  for (size_t i = 0; i < d_ref.size(); ++i) {
    d_ref[i] = p_ref.means[i] - scene.means[i];
    d_out[i] = p_out.means[i] - scene.means[i];
  }
  ASSERT_GT(testing::NormL2(d_ref), 1e-3);
  EXPECT_LE(RelL2(d_out, d_ref), 1e-4);
}

TEST(CudaBackendParity, PopulationUpdateMatchesCpu) {
  SKIP_WITHOUT_GPU();
  BackendPair b;
  const GaussianParams scene = MakeParityScene(200, 3, 51);
  b.Initialize(scene, 260);
  const RenderCamera cam = MakeParityCamera();
  const std::vector<float> target = RandomVector(static_cast<size_t>(cam.width) * cam.height * 3, 0.2f, 4);
  TrainStepConfig cfg;
  cfg.sh_degree = 3;
  for (Backend* be : {b.cpu.get(), b.gpu.get()}) {
    be->SetTrainingImages({cam}, {target.data()});
    be->TrainStep(cfg);
    be->AdamStep(AdamConfig());  // non-zero moments, so the resets are visible
  }
  // Copy the GPU's post-Adam state into the CPU so the update itself is compared exactly.
  GaussianParams p;
  OptimizerState st;
  b.gpu->ReadParameters(&p);
  b.gpu->ReadOptimizerState(&st);
  b.cpu->Initialize(p, 260);
  b.cpu->WriteOptimizerState(st);

  PopulationUpdate u;
  u.new_count = 250;
  u.updated = {3, 17, 42, 99};
  u.new_opacity_logits = {-1.f, 0.5f, 2.f, -3.f};
  u.log_scale_deltas = {-0.2f, -0.1f, -0.05f, -0.3f};
  u.copy_src = {3, 17, 42, 99, 3, 17};
  u.copy_dst = {10, 11, 200, 201, 249, 230};
  for (int64_t i = 200; i < 250; ++i) {
    if (i != 200 && i != 201 && i != 249 && i != 230) {
      u.copy_src.push_back(20 + (i % 7));  // never a destination
      u.copy_dst.push_back(i);
    }
  }
  u.reset_moments = {3, 17, 42, 99, 10, 11, 200, 201, 249, 230};
  b.cpu->ApplyPopulationUpdate(u);
  b.gpu->ApplyPopulationUpdate(u);
  ASSERT_EQ(b.gpu->Count(), 250);
  GaussianParams p_ref, p_out;
  b.cpu->ReadParameters(&p_ref);
  b.gpu->ReadParameters(&p_out);
  EXPECT_EQ(p_out.means, p_ref.means);
  EXPECT_EQ(p_out.quats, p_ref.quats);
  EXPECT_EQ(p_out.sh, p_ref.sh);
  EXPECT_EQ(p_out.opacity_logits, p_ref.opacity_logits);
  EXPECT_LE(MaxAbsDiff(p_out.log_scales, p_ref.log_scales), 1e-6);
  OptimizerState s_ref, s_out;
  b.cpu->ReadOptimizerState(&s_ref);
  b.gpu->ReadOptimizerState(&s_out);
  EXPECT_EQ(s_out.m.means, s_ref.m.means);
  EXPECT_EQ(s_out.v.sh, s_ref.v.sh);
  EXPECT_EQ(s_out.m.opacity_logits, s_ref.m.opacity_logits);
  EXPECT_EQ(s_out.steps, s_ref.steps);
  std::vector<float> o_ref, o_out;
  b.cpu->ReadOpacities(&o_ref);
  b.gpu->ReadOpacities(&o_out);
  ASSERT_EQ(o_out.size(), 250u);
  EXPECT_LE(MaxAbsDiff(o_out, o_ref), 1e-6);
  // Out-of-range indices are rejected, not written.
  PopulationUpdate bad;
  bad.new_count = 250;
  bad.reset_moments = {250};
  EXPECT_THROW(b.gpu->ApplyPopulationUpdate(bad), Error);
  bad.new_count = 261;
  bad.reset_moments.clear();
  EXPECT_THROW(b.gpu->ApplyPopulationUpdate(bad), Error);
}

// The trainer's iteration (TrainStep -> AdamStep -> noise) for a few dozen steps: both backends
// lower the loss along the same curve.
TEST(CudaBackendParity, TrainingLoopFollowsCpu) {
  SKIP_WITHOUT_GPU();
  BackendPair b;
  const GaussianParams scene = MakeParityScene(400, 1, 91);
  b.Initialize(scene, 400);
  const RenderCamera cam = MakeParityCamera();
  auto tgt_backend = CreateCpuBackend(false);
  tgt_backend->Initialize(MakeParityScene(400, 1, 92), 400);
  RenderOutput target;
  tgt_backend->Render(cam, 1, {0.f, 0.f, 0.f}, &target);
  std::vector<double> first(2), last(2);
  int k = 0;
  for (Backend* be : {b.cpu.get(), b.gpu.get()}) {
    be->SetTrainingImages({cam}, {target.rgb.data()});
    for (int it = 0; it < 40; ++it) {
      TrainStepConfig cfg;
      cfg.sh_degree = 1;
      be->TrainStep(cfg);
      if (it == 0) first[k] = be->LastStepStats().loss;
      be->AdamStep(AdamConfig());
      NoiseConfig nc;
      nc.scale = 1.f;
      nc.counter = it;
      be->AddPositionNoise(nc);
    }
    be->TrainStep(TrainStepConfig());
    last[k] = be->LastStepStats().loss;
    ++k;
  }
  EXPECT_NEAR(first[1], first[0], 1e-5);
  EXPECT_LT(last[0], 0.9 * first[0]) << "the CPU reference did not learn";
  EXPECT_NEAR(last[1], last[0], 0.05 * last[0]);  // the CPU goes 0.237 -> 0.118 here
}

TEST(CudaBackendParity, NonFiniteParametersAreCounted) {
  SKIP_WITHOUT_GPU();
  GaussianParams scene = MakeParityScene(50, 2, 61);
  scene.means[7] = std::nanf("");
  scene.sh[100] = INFINITY;
  auto gpu = CreateCudaBackend();
  gpu->Initialize(scene, 64);
  EXPECT_EQ(gpu->CountNonFinite(), 2);
  EXPECT_GT(gpu->PeakDeviceMemoryBytes(), 0);
  EXPECT_NE(gpu->Name().find("cuda"), std::string::npos);
}

TEST(CudaBackendParity, EmptyModelRendersBackground) {
  SKIP_WITHOUT_GPU();
  GaussianParams empty;
  empty.sh_degree = 0;
  auto gpu = CreateCudaBackend();
  gpu->Initialize(empty, 10);
  RenderOutput out;
  gpu->Render(MakeParityCamera(40, 30), 0, {0.2f, 0.4f, 0.6f}, &out);
  ASSERT_EQ(out.rgb.size(), 40u * 30u * 3u);
  for (size_t i = 0; i < out.rgb.size(); ++i) ASSERT_FLOAT_EQ(out.rgb[i], 0.2f * (1 + i % 3));
  EXPECT_EQ(out.num_visible, 0);
}

// The BA term with each penalty, with free track points (their gradient) and fixed ones (none).
class ReprojectionParity : public ::testing::TestWithParam<std::tuple<ReprojectionLossType, bool>> {};

TEST_P(ReprojectionParity, CameraAndTrackPointGradientsMatchCpu) {
  const ReprojectionLossType penalty = std::get<0>(GetParam());
  const bool free_points = std::get<1>(GetParam());
  SKIP_WITHOUT_GPU();
  BackendPair b;
  // Every Gaussian behind the camera: nothing is rendered, so the photometric
  // view-matrix gradient is exactly zero on both backends and the gradient read
  // back is the BA term's alone. (Differencing two steps instead, with and without
  // the term, mixes in the first step's parameter update: 1.8e-3 apart on the H100.)
  GaussianParams scene = MakeParityScene(300, 1, 31);
  for (int i = 0; i < 300; ++i) scene.means[i * 3 + 2] = -scene.means[i * 3 + 2];
  b.Initialize(scene, 300);
  const RenderCamera cam = MakeParityCamera();
  RenderOutput target;
  b.cpu->Render(cam, 1, {0, 0, 0}, &target);
  // Track points 1.5-6.5 in front of the camera in its field of view, observed with ~2 px of
  // noise (both sides of the 1 px Huber knee), one behind it (contributes 0 on both sides), and
  // one never observed. Points near the near plane would make the comparison a float-vs-double
  // test of 1/z there (they put the two 1.8e-3 apart).
  std::vector<ReprojectionObservation> obs;
  std::vector<float> points;
  const std::vector<float> noise = RandomVector(400, 2.f, 9), xyz = RandomVector(600, 1.f, 10);
  for (int j = 0; j < 200; ++j) {
    const float depth = 4.f + std::max(-2.5f, std::min(2.5f, xyz[3 * j + 2]));
    const float X = 0.3f * depth * xyz[3 * j], Y = 0.3f * depth * xyz[3 * j + 1], Z = depth + (j == 0 ? -50.f : 0.f);
    points.insert(points.end(), {X, Y, Z});
    const float* m = cam.cam_from_world.data();
    const float px = m[0] * X + m[1] * Y + m[2] * Z + m[3];
    const float py = m[4] * X + m[5] * Y + m[6] * Z + m[7];
    const float pz = m[8] * X + m[9] * Y + m[10] * Z + m[11];
    ReprojectionObservation o;
    o.x = cam.fx * px / pz + cam.cx + noise[2 * j];
    o.y = cam.fy * py / pz + cam.cy + noise[2 * j + 1];
    o.point = j;
    obs.push_back(o);
  }
  points.insert(points.end(), {0.f, 0.f, 5.f});  // unobserved
  std::array<CameraGradient, 2> photometric, with_ba;
  std::array<StepStats, 2> stats;
  std::array<TrackPointState, 2> tracks;
  int k = 0;
  for (Backend* be : {b.cpu.get(), b.gpu.get()}) {
    be->SetTrainingImages({cam}, {target.rgb.data()});
    be->SetTrackPoints(points);
    be->SetTrainingObservations({obs});
    TrainStepConfig cfg;
    cfg.sh_degree = 1;
    be->TrainStep(cfg);
    photometric[k] = be->ReadCameraGradient();
    cfg.reprojection_loss = penalty;
    cfg.huber_delta = 1.f;
    cfg.track_point_gradients = free_points;
    TrackPointAdamConfig adam;
    adam.lr = 1e-3f;
    // Two BA steps of different weights, each followed by a track-point step: the second
    // gradient must be the second step's alone (zeroed in between), and the second Adam move
    // is no longer lr * sign(g) but depends on the two gradients' ratio.
    cfg.reprojection_weight = 0.25f;
    be->TrainStep(cfg);
    be->TrackPointAdamStep(adam);
    cfg.reprojection_weight = 0.5f;
    be->TrainStep(cfg);
    with_ba[k] = be->ReadCameraGradient();
    stats[k] = be->LastStepStats();
    be->TrackPointAdamStep(adam);
    be->ReadTrackPointState(&tracks[k]);
    ++k;
  }
  EXPECT_GT(stats[0].reprojection_error, 1.0);  // ~2 px noise
  EXPECT_NEAR(stats[1].reprojection_error, stats[0].reprojection_error, 1e-4 * stats[0].reprojection_error);
  EXPECT_NEAR(stats[1].loss, stats[0].loss, 1e-4 * stats[0].loss);
  // The view matrix's 12 entries, then the 4 intrinsics.
  std::vector<float> ba_cpu(16), ba_gpu(16);
  for (int i = 0; i < 16; ++i) {
    const int src = i < 12 ? i : i - 12;
    auto entry = [&](const CameraGradient& g) { return i < 12 ? g.viewmat[src] : g.intrinsics[src]; };
    EXPECT_EQ(entry(photometric[0]), 0.f) << i;
    EXPECT_EQ(entry(photometric[1]), 0.f) << i;
    ba_cpu[i] = entry(with_ba[0]);
    ba_gpu[i] = entry(with_ba[1]);
  }
  float largest = 0.f;
  for (float g : ba_cpu) largest = std::max(largest, std::abs(g));
  EXPECT_GT(largest, 0.f);
  EXPECT_LE(RelL2(ba_gpu, ba_cpu), 1e-4);
  // The intrinsics block on its own (the view-matrix entries are ~fx X / z larger).
  const std::vector<float> k_cpu(ba_cpu.begin() + 12, ba_cpu.end()), k_gpu(ba_gpu.begin() + 12, ba_gpu.end());
  EXPECT_GT(std::abs(k_cpu[2]) + std::abs(k_cpu[3]), 0.f);
  EXPECT_LE(RelL2(k_gpu, k_cpu), 1e-4) << "BA term's intrinsics gradient";
  ASSERT_EQ(tracks[1].m.size(), points.size());
  if (!free_points) {
    // Fixed points: no gradient reached them, so Adam left them (and its moments) untouched.
    EXPECT_EQ(tracks[0].m, std::vector<float>(points.size(), 0.f));
    EXPECT_EQ(tracks[1].m, std::vector<float>(points.size(), 0.f));
    EXPECT_EQ(tracks[1].xyz, points);
    return;
  }
  // Track points: the gradients (through the first moments) and the moved points.
  EXPECT_GT(MaxAbsDiff(tracks[0].m, std::vector<float>(points.size(), 0.f)), 0.f);
  EXPECT_LE(RelL2(tracks[1].m, tracks[0].m), 1e-4) << "track point gradient";
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(tracks[0].m[3 * 200 + c], 0.f);  // the unobserved point
    EXPECT_EQ(tracks[1].m[3 * 200 + c], 0.f);
    EXPECT_EQ(tracks[1].xyz[3 * 200 + c], points[3 * 200 + c]);
  }
  EXPECT_LE(MaxAbsDiff(tracks[1].xyz, tracks[0].xyz), 1e-5);
  EXPECT_GT(MaxAbsDiff(tracks[0].xyz, points), 1.5e-3);  // two steps of up to lr = 1e-3 each
  EXPECT_EQ(tracks[1].steps, 2);
}

INSTANTIATE_TEST_SUITE_P(PenaltiesAndPoints, ReprojectionParity,
                         ::testing::Combine(::testing::Values(ReprojectionLossType::kL2,
                                                              ReprojectionLossType::kHuber),
                                            ::testing::Bool()));

class ImportanceParity : public ::testing::TestWithParam<ImportanceAttribution> {};

TEST_P(ImportanceParity, AccumulationMatchesCpu) {
  SKIP_WITHOUT_GPU();
  BackendPair b;
  const GaussianParams scene = MakeParityScene(400, 1, 71);
  b.Initialize(scene, 400);
  const RenderCamera cam = MakeParityCamera();
  const size_t np = static_cast<size_t>(cam.width) * cam.height;
  // phi maps in [0, 1] with structure (a ramp) plus noise, as the pass produces them.
  std::vector<float> hi = RandomVector(np, 0.5f, 5), lo = RandomVector(np, 0.5f, 6);
  for (size_t p = 0; p < np; ++p) {
    hi[p] = std::min(1.f, std::max(0.f, 0.5f + hi[p] * static_cast<float>(p % cam.width) / cam.width));
    lo[p] = std::min(1.f, std::max(0.f, 0.5f - lo[p]));
  }
  ViewAccumulation ref, out;
  b.cpu->AccumulateImportance(cam, 1, {0, 0, 0}, hi.data(), lo.data(), GetParam(), &ref);
  b.gpu->AccumulateImportance(cam, 1, {0, 0, 0}, hi.data(), lo.data(), GetParam(), &out);
  ASSERT_EQ(out.Size(), ref.Size());
  auto as_float = [](const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); };
  double total_w = 0;
  for (double w : ref.sum_weight) total_w += w;
  // The scene covers a good part of the view: blend weights sum to at most 1 per pixel; hits
  // count every composited Gaussian of a pixel, so several per covered pixel.
  ASSERT_GT(total_w, (GetParam() == ImportanceAttribution::kHits ? 2.0 : 0.2) * np);
  // fp32 atomics vs fp64 sums; a Gaussian on the 1/255 skip may flip for a few pixels.
  EXPECT_LE(RelL2(as_float(out.sum_weight), as_float(ref.sum_weight)), 1e-3);
  EXPECT_LE(RelL2(as_float(out.sum_phi_hi), as_float(ref.sum_phi_hi)), 1e-3);
  EXPECT_LE(RelL2(as_float(out.sum_phi_lo), as_float(ref.sum_phi_lo)), 1e-3);
  // Integer radii: a box on a rounding boundary may differ by a pixel between fp32 and fp64.
  int footprint_mismatches = 0;
  for (size_t i = 0; i < ref.Size(); ++i) footprint_mismatches += out.footprint[i] != ref.footprint[i];
  EXPECT_LE(footprint_mismatches, static_cast<int>(ref.Size() / 50));
  // The scores built from them agree as well (what the sampler consumes).
  ImportanceOptions options;
  options.attribution = GetParam();
  const ImportanceScores a = ComputeImportanceScores({ref}, options), g = ComputeImportanceScores({out}, options);
  EXPECT_LE(RelL2(g.importance, a.importance), 2e-3);
  EXPECT_LE(RelL2(g.redundancy, a.redundancy), 2e-3);
}

INSTANTIATE_TEST_SUITE_P(Attributions, ImportanceParity,
                         ::testing::Values(ImportanceAttribution::kHits, ImportanceAttribution::kBlendWeight));

}  // namespace
}  // namespace salientgs
