// Random inputs of the per-pair reductions shared by the CPU and the CPU-vs-CUDA
// parity tests: a PairMatchSet of random unit bearings and matches, and
// per-pair F / R / t / masks.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "colmap_ext/global_sfm/pair_reductions.h"

namespace salientgs {
namespace testing {

struct RandomPairInputs {
  PairMatchSet set;
  std::vector<double> f;        // [P, 9], unit norm
  std::vector<double> R;        // [P, 9]
  std::vector<double> t;        // [P, 3], unit
  std::vector<uint8_t> active;  // [M]
  std::vector<uint8_t> fit;     // [M]
};

// Pair sizes cover empty pairs, pairs below one CUDA block (128) and several blocks.
inline RandomPairInputs MakeRandomPairInputs(int num_pairs, int num_keypoints, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_int_distribution<int> keypoint(0, num_keypoints - 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  RandomPairInputs in;
  in.set.bearings.resize(3 * static_cast<size_t>(num_keypoints));
  for (int k = 0; k < num_keypoints; ++k) {
    const Eigen::Vector3d b = Eigen::Vector3d(0.4 * normal(rng), 0.4 * normal(rng), 1.0).normalized();
    for (int c = 0; c < 3; ++c) in.set.bearings[3 * k + c] = b(c);
  }
  const int sizes[] = {0, 1, 7, 127, 128, 129, 300, 1000};
  for (int p = 0; p < num_pairs; ++p) {
    const int n = p < 8 ? sizes[p] : static_cast<int>(uniform(rng) * 600);
    for (int k = 0; k < n; ++k) {
      in.set.matches.push_back(keypoint(rng));
      in.set.matches.push_back(keypoint(rng));
      in.active.push_back(uniform(rng) < 0.8 ? 1 : 0);
      in.fit.push_back(uniform(rng) < 0.5 ? 1 : 0);
    }
    in.set.offsets.push_back(in.set.offsets.back() + n);
    Eigen::Matrix<double, 9, 1> f;
    for (int k = 0; k < 9; ++k) f(k) = normal(rng);
    f.normalize();
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(0.3 * normal(rng), Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized())
            .toRotationMatrix();
    const Eigen::Vector3d t = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    for (int k = 0; k < 9; ++k) {
      in.f.push_back(f(k));
      in.R.push_back(R(k / 3, k % 3));
    }
    for (int k = 0; k < 3; ++k) in.t.push_back(t(k));
  }
  return in;
}

}  // namespace testing
}  // namespace salientgs
