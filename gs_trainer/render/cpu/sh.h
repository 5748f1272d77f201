// Real spherical harmonics up to degree 3 (gaussian_splatting.md §6), in the
// storage order of the coefficients, with their derivatives w.r.t. the
// components of the unit view direction. Templated on the scalar type so the
// finite-difference tests run in double.
#pragma once

namespace salientgs {
namespace cpu {

constexpr double kShC0 = 0.28209479177387814;
constexpr double kShC1 = 0.4886025119029199;
constexpr double kShC2[5] = {1.0925484305920792, -1.0925484305920792, 0.31539156525252005,
                             -1.0925484305920792, 0.5462742152960396};
constexpr double kShC3[7] = {-0.5900435899266435, 2.890611442640554, -0.4570457994644658,
                             0.3731763325901154, -0.4570457994644658, 1.445305721320277,
                             -0.5900435899266435};

// Basis values Y[k] for k < num_coeffs ((deg+1)^2) at unit direction (x, y, z);
// when dY is not null also dY[k][0..2] = dY_k/d(x, y, z), treating them as independent.
template <typename T>
void EvalShBasis(int num_coeffs, T x, T y, T z, T* Y, T (*dY)[3]) {
  const T c0 = T(kShC0), c1 = T(kShC1);
  auto set = [&](int k, T v, T dx, T dy, T dz) {
    Y[k] = v;
    if (dY) { dY[k][0] = dx; dY[k][1] = dy; dY[k][2] = dz; }
  };
  set(0, c0, T(0), T(0), T(0));
  if (num_coeffs <= 1) return;
  set(1, -c1 * y, T(0), -c1, T(0));
  set(2, c1 * z, T(0), T(0), c1);
  set(3, -c1 * x, -c1, T(0), T(0));
  if (num_coeffs <= 4) return;
  const T xx = x * x, yy = y * y, zz = z * z;
  const T a0 = T(kShC2[0]), a1 = T(kShC2[1]), a2 = T(kShC2[2]), a3 = T(kShC2[3]), a4 = T(kShC2[4]);
  set(4, a0 * x * y, a0 * y, a0 * x, T(0));
  set(5, a1 * y * z, T(0), a1 * z, a1 * y);
  set(6, a2 * (T(2) * zz - xx - yy), -T(2) * a2 * x, -T(2) * a2 * y, T(4) * a2 * z);
  set(7, a3 * x * z, a3 * z, T(0), a3 * x);
  set(8, a4 * (xx - yy), T(2) * a4 * x, -T(2) * a4 * y, T(0));
  if (num_coeffs <= 9) return;
  const T b0 = T(kShC3[0]), b1 = T(kShC3[1]), b2 = T(kShC3[2]), b3 = T(kShC3[3]), b4 = T(kShC3[4]),
          b5 = T(kShC3[5]), b6 = T(kShC3[6]);
  set(9, b0 * y * (T(3) * xx - yy), T(6) * b0 * x * y, b0 * (T(3) * xx - T(3) * yy), T(0));
  set(10, b1 * x * y * z, b1 * y * z, b1 * x * z, b1 * x * y);
  set(11, b2 * y * (T(4) * zz - xx - yy), -T(2) * b2 * x * y, b2 * (T(4) * zz - xx - T(3) * yy),
      T(8) * b2 * y * z);
  set(12, b3 * z * (T(2) * zz - T(3) * xx - T(3) * yy), -T(6) * b3 * x * z, -T(6) * b3 * y * z,
      b3 * (T(6) * zz - T(3) * xx - T(3) * yy));
  set(13, b4 * x * (T(4) * zz - xx - yy), b4 * (T(4) * zz - T(3) * xx - yy), -T(2) * b4 * x * y,
      T(8) * b4 * x * z);
  set(14, b5 * z * (xx - yy), T(2) * b5 * x * z, -T(2) * b5 * y * z, b5 * (xx - yy));
  set(15, b6 * x * (xx - T(3) * yy), b6 * (T(3) * xx - T(3) * yy), -T(6) * b6 * x * y, T(0));
}

}  // namespace cpu
}  // namespace salientgs
