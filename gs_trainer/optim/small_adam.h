// Adam on a small fixed-size parameter vector in double, with a learning rate
// per component: the camera refinements (one pose per view, one set of
// intrinsics per camera), each with its own moments and step count.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace salientgs {

template <int N>
struct SmallAdamState {
  Eigen::Matrix<double, N, 1> m = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, 1> v = Eigen::Matrix<double, N, 1>::Zero();
  int64_t steps = 0;
};

// Adds gradient `g` to the moments and returns the update -lr * m_hat / (sqrt(v_hat) + eps).
template <int N>
Eigen::Matrix<double, N, 1> SmallAdamStep(const Eigen::Matrix<double, N, 1>& g, const Eigen::Matrix<double, N, 1>& lr,
                                          double beta1, double beta2, double eps, SmallAdamState<N>* s) {
  const int64_t t = ++s->steps;
  s->m = beta1 * s->m + (1 - beta1) * g;
  s->v = beta2 * s->v + (1 - beta2) * g.cwiseProduct(g);
  const double c1 = 1 - std::pow(beta1, static_cast<double>(t));
  const double c2 = 1 - std::pow(beta2, static_cast<double>(t));
  Eigen::Matrix<double, N, 1> step;
  for (int k = 0; k < N; ++k) step(k) = -lr(k) * (s->m(k) / c1) / (std::sqrt(s->v(k) / c2) + eps);
  return step;
}

// Checkpoint layout of one state: m[N], v[N], steps.
template <int N>
void AppendSmallAdamState(const SmallAdamState<N>& s, std::vector<double>* out) {
  out->insert(out->end(), s.m.data(), s.m.data() + N);
  out->insert(out->end(), s.v.data(), s.v.data() + N);
  out->push_back(static_cast<double>(s.steps));
}

// Reads what AppendSmallAdamState wrote at `offset`; returns the offset after it.
template <int N>
size_t ReadSmallAdamState(const std::vector<double>& in, size_t offset, SmallAdamState<N>* s) {
  for (int k = 0; k < N; ++k) s->m(k) = in[offset + k];
  for (int k = 0; k < N; ++k) s->v(k) = in[offset + N + k];
  s->steps = static_cast<int64_t>(in[offset + 2 * N]);
  return offset + 2 * N + 1;
}

}  // namespace salientgs
