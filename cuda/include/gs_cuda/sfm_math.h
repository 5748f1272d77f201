// Per-match terms of the first-order mapper's per-pair reductions, written
// once for the CPU path (colmap_ext/global_sfm/pair_reductions.cc) and the
// CUDA kernels (cuda/sfm/*.cu): plain double arrays, row-major 3x3 matrices,
// host + device inline. Compiles without nvcc.
#pragma once

#include <cmath>

#ifdef __CUDACC__
#define SALIENTGS_SFM_HD __host__ __device__ __forceinline__
#else
#define SALIENTGS_SFM_HD inline
#endif

namespace salientgs {
namespace sfm_math {

// Lower-triangle entries of a symmetric 9x9 (epipolar form W) / 3x3
// (translation form A), row by row: (i, j) with j <= i -> i (i + 1) / 2 + j.
constexpr int kNumEpipolarFormEntries = 45;
constexpr int kNumTranslationFormEntries = 6;
SALIENTGS_SFM_HD constexpr int LowerIndex(int i, int j) { return i * (i + 1) / 2 + j; }

// a = vec(x2 x1^T) (row-major), so x2^T F x1 = a . vec(F).
SALIENTGS_SFM_HD void EpipolarRow(const double* x1, const double* x2, double* a /*[9]*/) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[3 * r + c] = x2[r] * x1[c];
  }
}

SALIENTGS_SFM_HD double Dot9(const double* a, const double* b) {
  double s = 0;
  for (int k = 0; k < 9; ++k) s += a[k] * b[k];
  return s;
}

// IRLS weight of the L1 epipolar loss (first_order_sfm.md section 9).
SALIENTGS_SFM_HD double IrlsWeight(double residual, double epsilon) { return 1.0 / (fabs(residual) + epsilon); }

SALIENTGS_SFM_HD void Rotate(const double* R, const double* x, double* y) {
  for (int r = 0; r < 3; ++r) y[r] = R[3 * r] * x[0] + R[3 * r + 1] * x[1] + R[3 * r + 2] * x[2];
}

SALIENTGS_SFM_HD void Cross(const double* a, const double* b, double* c) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

SALIENTGS_SFM_HD double Dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The two rays r1 = R x1 (centre 1) and r2 = x2 meet in front of both cameras
// when t is centre 1 seen from camera 2 (no triangulation, section 4).
SALIENTGS_SFM_HD bool RaysCheiral(const double* r1, const double* r2, const double* t) {
  double n1[3], n2[3], n3[3];
  Cross(r1, t, n1);
  Cross(r2, t, n2);
  Cross(r1, r2, n3);
  return Dot3(n1, n2) > 0 && Dot3(n1, n3) > 0 && Dot3(n2, n3) > 0;
}

// Per match of a pair with rotation R (x2 ~ R x1 + t): r1 = R x1 and the
// translation constraint m = r1 x x2 (t . m = 0 for an exact match, and
// |m| = sin of the ray angle: the parallax).
SALIENTGS_SFM_HD void TranslationRow(const double* R, const double* x1, const double* x2, double* r1, double* m) {
  Rotate(R, x1, r1);
  Cross(r1, x2, m);
}

}  // namespace sfm_math
}  // namespace salientgs
