// Kernel-level CPU-vs-CUDA parity where the backend interface hides the intermediate results:
// tile binning (lists and their depth order against cpu/rasterize.h) and the L1 / SSIM loss
// kernels (against cpu/ssim.h). Skipped without a GPU.
#include <gtest/gtest.h>

#include <set>

#include "cuda/include/gs_cuda/device.h"
#include "cuda/include/gs_cuda/device_buffer.h"
#include "cuda/include/gs_cuda/loss.h"
#include "cuda/include/gs_cuda/projection.h"
#include "cuda/include/gs_cuda/tile_binning.h"
#include "gs_trainer/render/cpu/rasterize.h"
#include "gs_trainer/render/cpu/ssim.h"
#include "tests/cuda/parity_scene.h"

namespace salientgs {
namespace {

using cuda::DeviceBuffer;

#define SKIP_WITHOUT_GPU() \
  if (!cuda::DeviceAvailable()) GTEST_SKIP() << "no CUDA device: " << cuda::DeviceDescription()

TEST(KernelParity, TileListsMatchCpuBinning) {
  SKIP_WITHOUT_GPU();
  const int n = 3000;
  const GaussianParams scene = testing::MakeParityScene(n, 0, 71);
  const RenderCamera cam = testing::MakeParityCamera(160, 120);
  // CPU reference binning (double).
  const cpu::ParamArrays<double> pd = cpu::ParamArrays<double>::From(scene);
  cpu::RenderState<double> st;
  cpu::RenderForward(pd, cpu::CameraT<double>::From(cam), 0, {0.0, 0.0, 0.0}, cpu::RasterSettings(), &st);

  // GPU projection + binning.
  cudaStream_t stream = nullptr;
  DeviceBuffer<float> means, quats, log_scales, logits, sh;
  means.CopyFromHost(scene.means, stream);
  quats.CopyFromHost(scene.quats, stream);
  log_scales.CopyFromHost(scene.log_scales, stream);
  logits.CopyFromHost(scene.opacity_logits, stream);
  sh.CopyFromHost(scene.sh, stream);
  DeviceBuffer<int> radii(2 * n);
  DeviceBuffer<float> means2d(2 * n), depths(n), conics(3 * n), opacities(n);
  cuda::DeviceGaussians g;
  g.means = means.data();
  g.quats = quats.data();
  g.log_scales = log_scales.data();
  g.opacity_logits = logits.data();
  g.sh = sh.data();
  g.num_sh_coeffs = 1;
  g.num_gaussians = n;
  cuda::RasterCamera rc;
  for (int k = 0; k < 12; ++k) rc.viewmat[k] = cam.cam_from_world[k];
  rc.fx = cam.fx;
  rc.fy = cam.fy;
  rc.cx = cam.cx;
  rc.cy = cam.cy;
  rc.width = cam.width;
  rc.height = cam.height;
  cuda::ProjectedGaussians proj;
  proj.radii = radii.data();
  proj.means2d = means2d.data();
  proj.depths = depths.data();
  proj.conics = conics.data();
  proj.opacities = opacities.data();
  cuda::ProjectionForward(g, rc, proj, stream);
  cuda::TileBinner binner;
  const int64_t pairs = binner.Bin(n, radii.data(), means2d.data(), depths.data(), cam.width, cam.height, stream);
  ASSERT_GT(pairs, n);
  const std::vector<int> gpu_radii = radii.ToHost(stream);
  std::vector<int> ranges(2 * binner.grid_x() * binner.grid_y()), ids(pairs);
  CUDA_CHECK(cudaMemcpy(ranges.data(), binner.tile_ranges(), ranges.size() * sizeof(int), cudaMemcpyDeviceToHost));
  CUDA_CHECK(cudaMemcpy(ids.data(), binner.gaussian_ids(), pairs * sizeof(int), cudaMemcpyDeviceToHost));
  ASSERT_EQ(binner.grid_x(), st.grid_x);
  ASSERT_EQ(binner.grid_y(), st.grid_y);

  // Radii agree except (rarely) by one pixel at a ceil boundary; tiles touched by such a Gaussian
  // may legitimately differ, every other tile list must be identical (same members, same order).
  std::set<int> mismatched;
  for (int i = 0; i < n; ++i) {
    const int rx = st.projected[i].valid ? st.projected[i].radius_x : 0;
    const int ry = st.projected[i].valid ? st.projected[i].radius_y : 0;
    if (gpu_radii[2 * i] != rx || gpu_radii[2 * i + 1] != ry) {
      EXPECT_LE(std::abs(gpu_radii[2 * i] - rx), 1) << i;
      EXPECT_LE(std::abs(gpu_radii[2 * i + 1] - ry), 1) << i;
      mismatched.insert(i);
    }
  }
  EXPECT_LE(mismatched.size(), static_cast<size_t>(n / 100));
  int compared = 0;
  for (int t = 0; t < st.grid_x * st.grid_y; ++t) {
    const std::vector<int32_t>& ref = st.tile_lists[t];
    const std::vector<int> got(ids.begin() + ranges[2 * t], ids.begin() + ranges[2 * t + 1]);
    bool touched = false;
    for (int i : ref) touched |= mismatched.count(i) > 0;
    for (int i : got) touched |= mismatched.count(i) > 0;
    if (touched) continue;
    ++compared;
    ASSERT_EQ(got, std::vector<int>(ref.begin(), ref.end())) << "tile " << t;
  }
  EXPECT_GE(compared, st.grid_x * st.grid_y * 9 / 10);
}

TEST(KernelParity, L1AndSsimMatchCpu) {
  SKIP_WITHOUT_GPU();
  const int w = 53, h = 37;  // partial 16x16 tiles on both axes
  const size_t count = static_cast<size_t>(w) * h * 3;
  std::vector<float> x = testing::RandomVector(count, 0.2f, 81), y = testing::RandomVector(count, 0.2f, 82);
  for (size_t i = 0; i < count; ++i) {  // correlated images in [0, 1]
    y[i] = std::min(1.f, std::max(0.f, 0.5f + y[i]));
    x[i] = std::min(1.f, std::max(0.f, y[i] + 0.5f * x[i]));
  }
  const float lambda = 0.2f;
  std::vector<double> xd(x.begin(), x.end()), yd(y.begin(), y.end()), v_ref;
  const cpu::PhotometricLossResult<double> ref = cpu::PhotometricLoss<double>(xd.data(), yd.data(), w, h, lambda, &v_ref);

  cudaStream_t stream = nullptr;
  DeviceBuffer<float> dx, dy, partials(9 * static_cast<size_t>(w) * h), v(count);
  DeviceBuffer<double> sums(2);
  dx.CopyFromHost(x, stream);
  dy.CopyFromHost(y, stream);
  sums.ZeroAsync(stream);
  v.ZeroAsync(stream);
  const int64_t windows = 3ll * (w - 10) * (h - 10);
  cuda::L1Loss(dx.data(), dy.data(), w, h, (1.f - lambda) / count, sums.data(), v.data(), stream);
  cuda::SsimForward(dx.data(), dy.data(), w, h, sums.data() + 1, partials.data(), stream);
  cuda::SsimBackward(dx.data(), dy.data(), w, h, partials.data(), -lambda / windows, v.data(), stream);
  const std::vector<double> s = sums.ToHost(stream);
  EXPECT_NEAR(s[0] / count, ref.l1, 1e-6);
  EXPECT_NEAR(s[1] / windows, ref.ssim, 1e-5);
  const std::vector<float> v_out = v.ToHost(stream);
  const std::vector<float> v_ref_f(v_ref.begin(), v_ref.end());
  EXPECT_LE(testing::RelL2(v_out, v_ref_f), 1e-4);
  // Too small for valid windows: a clear error, not a crash.
  EXPECT_THROW(cuda::SsimForward(dx.data(), dy.data(), 10, 10, sums.data(), partials.data(), stream), Error);
}

}  // namespace
}  // namespace salientgs
