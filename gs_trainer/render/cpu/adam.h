// Adam with PyTorch semantics and bias correction (gaussian_splatting.md §8).
#pragma once

#include <cmath>
#include <cstdint>

namespace salientgs {
namespace cpu {

struct AdamScalars {
  double lr = 0, beta1 = 0.9, beta2 = 0.999, eps = 1e-15;
  double bc1 = 1, bc2 = 1;  // bias corrections 1 - beta^t

  // `step`: the 1-based step count after incrementing.
  static AdamScalars Make(double lr, double beta1, double beta2, double eps, int64_t step) {
    AdamScalars a;
    a.lr = lr; a.beta1 = beta1; a.beta2 = beta2; a.eps = eps;
    a.bc1 = 1.0 - std::pow(beta1, static_cast<double>(step));
    a.bc2 = 1.0 - std::pow(beta2, static_cast<double>(step));
    return a;
  }
};

// theta -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps), one element.
template <typename T>
inline void AdamElement(T* param, T g, T* m, T* v, const AdamScalars& a) {
  *m = T(a.beta1) * *m + T(1.0 - a.beta1) * g;
  *v = T(a.beta2) * *v + T(1.0 - a.beta2) * g * g;
  *param -= T(a.lr) * (*m / T(a.bc1)) / (std::sqrt(*v / T(a.bc2)) + T(a.eps));
}

// n elements with one set of scalars; `group_of(i)` picks the scalars per element.
template <typename T, typename GroupFn>
void AdamUpdate(T* param, const T* grad, T* m, T* v, int64_t n, const GroupFn& group_of) {
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) AdamElement(&param[i], grad[i], &m[i], &v[i], group_of(i));
}

}  // namespace cpu
}  // namespace salientgs
