// Finite-difference checks (double precision) of every op of the CPU
// reference: projection + SH + rasteriser (all parameter blocks), the
// view-matrix and intrinsics gradients, SSIM, the photometric loss and Adam.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include <Eigen/Geometry>

#include "gs_trainer/render/cpu/adam.h"
#include "gs_trainer/render/cpu/rasterize.h"
#include "gs_trainer/render/cpu/ssim.h"

namespace salientgs {
namespace {

using cpu::CameraT;
using cpu::ParamArrays;

// A few Gaussians well in front of the camera, depths well separated.
ParamArrays<double> MakeScene(int n, int sh_degree, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  ParamArrays<double> p;
  p.sh_degree = sh_degree;
  p.Resize(n);
  for (int i = 0; i < n; ++i) {
    p.means[i * 3 + 0] = 0.5 * u(*rng);
    p.means[i * 3 + 1] = 0.4 * u(*rng);
    p.means[i * 3 + 2] = 1.0 + 0.5 * i;  // separated depths
    for (int a = 0; a < 3; ++a) p.log_scales[i * 3 + a] = std::log(0.12 + 0.05 * (u(*rng) + 1)) + 0.1 * i;
    for (int a = 0; a < 4; ++a) p.quats[i * 4 + a] = u(*rng) + (a == 0 ? 1.5 : 0.0);
    p.opacity_logits[i] = 1.5 * u(*rng);  // opacities in ~[0.18, 0.82]
    for (int k = 0; k < p.K(); ++k)
      for (int c = 0; c < 3; ++c) p.sh[(i * p.K() + k) * 3 + c] = (k == 0 ? 0.8 : 0.25) * u(*rng);
  }
  return p;
}

CameraT<double> MakeCamera(int W, int H) {
  CameraT<double> cam;
  const double a = 0.05, b = -0.08;
  cam.R = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
  cam.t = Eigen::Vector3d(0.05, -0.03, 0.2);
  cam.fx = 38;
  cam.fy = 41;
  cam.cx = W / 2.0 - 0.7;
  cam.cy = H / 2.0 + 0.4;
  cam.width = W;
  cam.height = H;
  return cam;
}

struct Weights {
  std::vector<double> rgb, alpha;
};

double WeightedRender(const ParamArrays<double>& p, const CameraT<double>& cam, const Weights& w,
                      const cpu::RasterSettings& settings, const std::array<double, 3>& bg) {
  cpu::RenderState<double> st;
  cpu::RenderForward(p, cam, p.sh_degree, bg, settings, &st);
  double L = 0;
  for (size_t i = 0; i < st.rgb.size(); ++i) L += w.rgb[i] * st.rgb[i];
  for (size_t i = 0; i < st.alpha.size(); ++i) L += w.alpha[i] * st.alpha[i];
  return L;
}

double CentralDifference(const std::function<double()>& f, double* x) {
  const double x0 = *x;
  const double h = 1e-6 * std::max(1.0, std::abs(x0));
  *x = x0 + h;
  const double fp = f();
  *x = x0 - h;
  const double fm = f();
  *x = x0;
  return (fp - fm) / (2 * h);
}

void ExpectBlockClose(const std::string& name, const std::vector<double>& analytic,
                      const std::vector<double>& numeric, double rel_l2_tol) {
  ASSERT_EQ(analytic.size(), numeric.size());
  double num = 0, den = 0;
  for (size_t i = 0; i < analytic.size(); ++i) {
    num += (analytic[i] - numeric[i]) * (analytic[i] - numeric[i]);
    den += numeric[i] * numeric[i];
    EXPECT_NEAR(analytic[i], numeric[i], 1e-6 + 1e-4 * std::abs(numeric[i])) << name << "[" << i << "]";
  }
  EXPECT_GT(den, 0) << name << ": gradient block is identically zero, the test checks nothing";
  EXPECT_LE(std::sqrt(num / std::max(den, 1e-300)), rel_l2_tol) << name;
}

// `with_clamped`: a 7th, large Gaussian whose mean lies beyond the Jacobian's FoV clamp band
// (to the right and below) while its footprint still covers pixels.
void CheckRenderGradients(const cpu::RasterSettings& settings, int sh_degree, double tol, bool with_clamped = false) {
  std::mt19937 rng(7);
  const int W = 40, H = 32;
  ParamArrays<double> p = MakeScene(6, 3, &rng);
  CameraT<double> cam = MakeCamera(W, H);
  if (with_clamped) {
    ParamArrays<double> q = MakeScene(7, 3, &rng);
    for (int64_t i = 0; i < 6; ++i) {  // keep the first six as they were
      for (int a = 0; a < 3; ++a) {
        q.means[i * 3 + a] = p.means[i * 3 + a];
        q.log_scales[i * 3 + a] = p.log_scales[i * 3 + a];
      }
      for (int a = 0; a < 4; ++a) q.quats[i * 4 + a] = p.quats[i * 4 + a];
      q.opacity_logits[i] = p.opacity_logits[i];
      for (int k = 0; k < p.K() * 3; ++k) q.sh[i * p.K() * 3 + k] = p.sh[i * p.K() * 3 + k];
    }
    // Camera point (1.8, 1.5, 2.2): x/z 0.82 and y/z 0.68, beyond the band (0.70 and 0.50 here).
    const Eigen::Vector3d world = cam.R.transpose() * (Eigen::Vector3d(1.8, 1.5, 2.2) - cam.t);
    for (int a = 0; a < 3; ++a) {
      q.means[6 * 3 + a] = world(a);
      q.log_scales[6 * 3 + a] = std::log(0.6);
    }
    q.opacity_logits[6] = 1.0;
    p = q;
  }
  const std::array<double, 3> bg = {0.2, 0.5, 0.9};
  Weights w;
  std::uniform_real_distribution<double> u(-1, 1);
  w.rgb.resize(W * H * 3);
  w.alpha.resize(W * H);
  for (double& x : w.rgb) x = u(rng);
  for (double& x : w.alpha) x = u(rng);

  cpu::RenderState<double> st;
  cpu::RenderForward(p, cam, sh_degree, bg, settings, &st);
  ASSERT_EQ(st.num_visible, with_clamped ? 7 : 6);
  if (with_clamped) {  // the 7th is clamped in both axes
    cpu::ProjectionCache<double> c;
    cpu::ProjectGaussian(p, 6, cam, sh_degree, settings, &c);
    ASSERT_TRUE(c.clamp_x && c.clamp_y);
  }
  ParamArrays<double> grads;
  cpu::CameraGrad<double> v_camera;
  cpu::RenderBackward(p, cam, st, w.rgb.data(), w.alpha.data(), &grads, &v_camera);
  const std::array<double, 16>& v_viewmat = v_camera.viewmat;

  auto f = [&]() {
    cpu::RenderState<double> s2;
    cpu::RenderForward(p, cam, sh_degree, bg, settings, &s2);
    double L = 0;
    for (size_t i = 0; i < s2.rgb.size(); ++i) L += w.rgb[i] * s2.rgb[i];
    for (size_t i = 0; i < s2.alpha.size(); ++i) L += w.alpha[i] * s2.alpha[i];
    return L;
  };
  auto check = [&](const std::string& name, std::vector<double>* param, const std::vector<double>& g) {
    std::vector<double> numeric(param->size());
    for (size_t i = 0; i < param->size(); ++i) numeric[i] = CentralDifference(f, &(*param)[i]);
    ExpectBlockClose(name, g, numeric, tol);
  };
  check("means", &p.means, grads.means);
  check("log_scales", &p.log_scales, grads.log_scales);
  check("quats", &p.quats, grads.quats);
  check("opacity_logits", &p.opacity_logits, grads.opacity_logits);
  // SH: only coefficients of active bands have gradients; check all (inactive must be 0 both ways).
  check("sh", &p.sh, grads.sh);

  // View matrix: the unconstrained 3x4 [R | t].
  std::vector<double> vm_an, vm_fd;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      double* x = c < 3 ? &cam.R(r, c) : &cam.t(r);
      vm_fd.push_back(CentralDifference(f, x));
      vm_an.push_back(v_viewmat[r * 4 + c]);
    }
  }
  ExpectBlockClose("viewmat", vm_an, vm_fd, tol);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(v_viewmat[12 + c], 0.0);

  // Intrinsics (fx, fy, cx, cy), the FoV clamp included.
  std::vector<double> k_fd = {CentralDifference(f, &cam.fx), CentralDifference(f, &cam.fy),
                              CentralDifference(f, &cam.cx), CentralDifference(f, &cam.cy)};
  std::vector<double> k_an(v_camera.intrinsics.begin(), v_camera.intrinsics.end());
  ExpectBlockClose("intrinsics", k_an, k_fd, tol);
}

TEST(RenderGradient, SmoothModeAllBlocksSh3) {
  cpu::RasterSettings smooth;
  smooth.smooth = true;
  CheckRenderGradients(smooth, 3, 1e-6);
}

TEST(RenderGradient, SmoothModeSh1) {
  cpu::RasterSettings smooth;
  smooth.smooth = true;
  CheckRenderGradients(smooth, 1, 1e-6);
}

TEST(RenderGradient, SmoothModeWithAGaussianBeyondTheFovClamp) {
  cpu::RasterSettings smooth;
  smooth.smooth = true;
  CheckRenderGradients(smooth, 3, 1e-6, true);
}

TEST(RenderGradient, ProductionMode) {
  // Thresholds on: the gradient of the active branch; a perturbation of 1e-6
  // does not flip any switch in this scene.
  CheckRenderGradients(cpu::RasterSettings(), 3, 1e-5);
}

TEST(RenderForward, CompositingWeightsSumToOne) {
  std::mt19937 rng(3);
  ParamArrays<double> p = MakeScene(6, 3, &rng);
  CameraT<double> cam = MakeCamera(40, 32);
  // With a white background and all colours forced to 0, rgb = T_final.
  for (double& x : p.sh) x = 0;
  for (int i = 0; i < p.Size(); ++i)
    for (int c = 0; c < 3; ++c) p.sh[(i * p.K()) * 3 + c] = -0.5 / cpu::kShC0;
  cpu::RenderState<double> st;
  cpu::RenderForward(p, cam, 3, {1.0, 1.0, 1.0}, cpu::RasterSettings(), &st);
  for (size_t i = 0; i < st.alpha.size(); ++i) {
    EXPECT_NEAR(st.rgb[i * 3], st.final_T[i], 1e-12);
    EXPECT_NEAR(st.alpha[i] + st.final_T[i], 1.0, 1e-12);
  }
}

TEST(RenderForward, PixelCentreConvention) {
  // One small isotropic Gaussian exactly at the centre of pixel (10, 7):
  // that pixel is the brightest, and its two neighbours in x are equal.
  ParamArrays<double> p;
  p.sh_degree = 0;
  p.Resize(1);
  CameraT<double> cam;
  cam.fx = cam.fy = 20;
  cam.cx = 16;
  cam.cy = 12;
  cam.width = 32;
  cam.height = 24;
  const double z = 2;
  p.means = {(10.5 - cam.cx) * z / cam.fx, (7.5 - cam.cy) * z / cam.fy, z};
  p.log_scales = {std::log(0.05), std::log(0.05), std::log(0.05)};
  p.quats = {1, 0, 0, 0};
  p.opacity_logits = {2.0};
  p.sh = {1, 1, 1};
  cpu::RenderState<double> st;
  cpu::RenderForward(p, cam, 0, {0, 0, 0}, cpu::RasterSettings(), &st);
  const auto at = [&](int col, int row) { return st.alpha[row * 32 + col]; };
  EXPECT_GT(at(10, 7), at(9, 7));
  EXPECT_GT(at(10, 7), at(10, 6));
  EXPECT_NEAR(at(9, 7), at(11, 7), 1e-12);
  EXPECT_NEAR(at(10, 6), at(10, 8), 1e-12);
}

TEST(Ssim, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const int W = 17, H = 14;
  std::vector<double> x(W * H * 3), y(W * H * 3);
  for (size_t i = 0; i < x.size(); ++i) {
    y[i] = u(rng);
    x[i] = 0.6 * y[i] + 0.4 * u(rng);
  }
  std::vector<double> grad;
  const double s = cpu::Ssim(x.data(), y.data(), W, H, &grad);
  EXPECT_GT(s, 0);
  EXPECT_LT(s, 1);
  EXPECT_NEAR(cpu::Ssim(y.data(), y.data(), W, H, static_cast<std::vector<double>*>(nullptr)), 1.0, 1e-12);
  std::vector<double> numeric(x.size());
  auto f = [&]() { return cpu::Ssim(x.data(), y.data(), W, H, static_cast<std::vector<double>*>(nullptr)); };
  for (size_t i = 0; i < x.size(); ++i) numeric[i] = CentralDifference(f, &x[i]);
  ExpectBlockClose("ssim", grad, numeric, 1e-6);
}

TEST(PhotometricLoss, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  const int W = 13, H = 12;
  std::vector<double> x(W * H * 3), y(W * H * 3);
  for (size_t i = 0; i < x.size(); ++i) {
    y[i] = u(rng);
    x[i] = y[i] + (u(rng) < 0.5 ? -1 : 1) * (0.01 + 0.2 * u(rng));  // no zero differences
  }
  std::vector<double> grad;
  const auto r = cpu::PhotometricLoss<double>(x.data(), y.data(), W, H, 0.2, &grad);
  EXPECT_NEAR(r.loss, 0.8 * r.l1 + 0.2 * (1 - r.ssim), 1e-15);
  std::vector<double> numeric(x.size());
  auto f = [&]() {
    return cpu::PhotometricLoss<double>(x.data(), y.data(), W, H, 0.2, nullptr).loss;
  };
  for (size_t i = 0; i < x.size(); ++i) numeric[i] = CentralDifference(f, &x[i]);
  ExpectBlockClose("loss", grad, numeric, 1e-6);
}

TEST(Ssim, RejectsTinyImages) {
  std::vector<double> x(10 * 10 * 3, 0.5);
  EXPECT_THROW(cpu::Ssim(x.data(), x.data(), 10, 10, static_cast<std::vector<double>*>(nullptr)),
               salientgs::Error);
}

TEST(Adam, MatchesTheClosedFormOfTwoSteps) {
  // Two steps by hand, PyTorch formula with bias correction.
  double p = 1.0, m = 0, v = 0;
  const double lr = 0.1, b1 = 0.9, b2 = 0.999, eps = 1e-15;
  cpu::AdamElement(&p, 0.5, &m, &v, cpu::AdamScalars::Make(lr, b1, b2, eps, 1));
  EXPECT_NEAR(p, 1.0 - lr, 1e-12);  // first step: m_hat/sqrt(v_hat) = sign(g)
  cpu::AdamElement(&p, -0.25, &m, &v, cpu::AdamScalars::Make(lr, b1, b2, eps, 2));
  const double m2 = 0.9 * 0.05 + 0.1 * -0.25, v2 = 0.999 * 0.001 * 0.25 + 0.001 * 0.0625;
  const double expected = 0.9 - lr * (m2 / (1 - 0.81)) / (std::sqrt(v2 / (1 - 0.999 * 0.999)) + eps);
  EXPECT_NEAR(p, expected, 1e-12);
}

}  // namespace
}  // namespace salientgs
