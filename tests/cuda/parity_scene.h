// Random scenes and comparison helpers of the CPU-vs-CUDA parity tests. The CPU backend in
// double precision (gs_trainer/render/cpu_backend.cc) is the reference: nothing here
// re-implements the math.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gs_trainer/render/backend.h"

namespace salientgs {
namespace testing {

// n Gaussians spread over the view frustum of MakeParityCamera, with every parameter block random
// (so no gradient block is trivially zero), opacities in ~[0.18, 0.89].
inline GaussianParams MakeParityScene(int n, int sh_degree, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  GaussianParams p;
  p.sh_degree = sh_degree;
  p.Resize(n);
  const int k = p.K();
  for (int i = 0; i < n; ++i) {
    const float z = 2.5f + 2.f * (u(rng) + 1.f);
    p.means[i * 3 + 0] = 0.45f * z * u(rng);
    p.means[i * 3 + 1] = 0.35f * z * u(rng);
    p.means[i * 3 + 2] = z;
    for (int a = 0; a < 3; ++a) p.log_scales[i * 3 + a] = std::log(0.06f + 0.05f * (u(rng) + 1.f));
    for (int a = 0; a < 4; ++a) p.quats[i * 4 + a] = u(rng) + (a == 0 ? 1.2f : 0.f);
    p.opacity_logits[i] = -0.5f + 2.f * (u(rng) + 1.f) * 0.9f - 1.f;
    for (int c = 0; c < k; ++c)
      for (int ch = 0; ch < 3; ++ch) p.sh[(i * k + c) * 3 + ch] = (c == 0 ? 0.9f : 0.2f) * u(rng);
  }
  return p;
}

// 100x76 pixels (7 x 5 tiles, partial tiles at the right and bottom), a rotated and shifted pose.
inline RenderCamera MakeParityCamera(int width = 100, int height = 76) {
  RenderCamera cam;
  const double a = 0.06, b = -0.04;  // small rotations about y then x
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  // R = Ry(a) * Rx(b)
  const double r[9] = {ca, sa * sb, sa * cb, 0, cb, -sb, -sa, ca * sb, ca * cb};
  const double t[3] = {0.1, -0.05, 0.3};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) cam.cam_from_world[i * 4 + j] = static_cast<float>(r[i * 3 + j]);
    cam.cam_from_world[i * 4 + 3] = static_cast<float>(t[i]);
  }
  cam.fx = 95.f;
  cam.fy = 92.f;
  cam.cx = width / 2.f - 1.3f;
  cam.cy = height / 2.f + 0.8f;
  cam.width = width;
  cam.height = height;
  return cam;
}

inline std::vector<float> RandomVector(size_t n, float scale, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, scale);
  std::vector<float> v(n);
  for (float& x : v) x = g(rng);
  return v;
}

// |a - b|_2 / |b|_2 (b the reference).
inline double RelL2(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double num = 0, den = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    num += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    den += double(b[i]) * b[i];
  }
  return std::sqrt(num) / std::max(std::sqrt(den), 1e-30);
}

inline double MaxAbsDiff(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, std::abs(double(a[i]) - b[i]));
  return m;
}

// Fraction of entries with |a - b| > tol.
inline double FractionAbove(const std::vector<float>& a, const std::vector<float>& b, double tol) {
  EXPECT_EQ(a.size(), b.size());
  size_t above = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) above += std::abs(double(a[i]) - b[i]) > tol;
  return a.empty() ? 0.0 : double(above) / a.size();
}

inline double NormL2(const std::vector<float>& a) {
  double s = 0;
  for (float x : a) s += double(x) * x;
  return std::sqrt(s);
}

// Compares every gradient block by relative L2 error (design doc section 14.2 parity bounds).
inline void ExpectGradientsClose(const GaussianParams& gpu, const GaussianParams& cpu, double tol,
                                 const std::string& what) {
  const std::pair<const char*, std::pair<const std::vector<float>*, const std::vector<float>*>> blocks[] = {
      {"means", {&gpu.means, &cpu.means}},
      {"log_scales", {&gpu.log_scales, &cpu.log_scales}},
      {"quats", {&gpu.quats, &cpu.quats}},
      {"opacity_logits", {&gpu.opacity_logits, &cpu.opacity_logits}},
      {"sh", {&gpu.sh, &cpu.sh}}};
  for (const auto& [name, ab] : blocks) {
    ASSERT_EQ(ab.first->size(), ab.second->size()) << what << " " << name;
    ASSERT_GT(NormL2(*ab.second), 0.0) << what << ": reference gradient of " << name << " is zero";
    EXPECT_LE(RelL2(*ab.first, *ab.second), tol) << what << ": gradient block " << name;
  }
}

}  // namespace testing
}  // namespace salientgs
