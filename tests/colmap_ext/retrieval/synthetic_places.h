// Synthetic SIFT-like descriptor sets for retrieval tests: every image shows
// one "place"; half of its descriptors come from that place's own visual
// words, half from words shared by all places (background clutter).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "colmap_ext/io/features.h"

namespace salientgs {
namespace testing {

struct SyntheticPlaces {
  std::vector<FeatureDescriptors> descriptors;  // per image
  std::vector<int> place;                       // per image
  std::vector<std::string> names;               // "p<place>_<image>.jpg"
};

// A random non-negative direction scaled like COLMAP's RootSIFT (L2 ~512).
inline Eigen::VectorXf RandomWord(std::mt19937* rng) {
  std::uniform_real_distribution<float> u(0.f, 1.f);
  Eigen::VectorXf w(128);
  for (int d = 0; d < 128; ++d) w(d) = u(*rng) < 0.3f ? u(*rng) : 0.f;
  return w / std::max(w.norm(), 1e-6f) * 512.f;
}

inline SyntheticPlaces MakeSyntheticPlaces(int num_places, int images_per_place, int descriptors_per_image,
                                           uint32_t seed = 7, int words_per_place = 30,
                                           int shared_words = 60, float noise = 25.f) {
  std::mt19937 rng(seed);
  std::vector<Eigen::VectorXf> shared;
  for (int w = 0; w < shared_words; ++w) shared.push_back(RandomWord(&rng));
  std::vector<std::vector<Eigen::VectorXf>> own(num_places);
  for (auto& words : own) {
    for (int w = 0; w < words_per_place; ++w) words.push_back(RandomWord(&rng));
  }
  std::normal_distribution<float> gauss(0.f, noise);
  SyntheticPlaces out;
  for (int p = 0; p < num_places; ++p) {
    for (int i = 0; i < images_per_place; ++i) {
      FeatureDescriptors d(descriptors_per_image, 128);
      for (int r = 0; r < descriptors_per_image; ++r) {
        const bool from_place = (r % 2) == 0;
        const auto& pool = from_place ? own[p] : shared;
        const Eigen::VectorXf& word = pool[rng() % pool.size()];
        for (int c = 0; c < 128; ++c) {
          d(r, c) = static_cast<uint8_t>(std::clamp(word(c) + gauss(rng), 0.f, 255.f));
        }
      }
      out.descriptors.push_back(std::move(d));
      out.place.push_back(p);
      out.names.push_back("p" + std::to_string(p) + "_" + std::to_string(i) + ".jpg");
    }
  }
  return out;
}

}  // namespace testing
}  // namespace salientgs
