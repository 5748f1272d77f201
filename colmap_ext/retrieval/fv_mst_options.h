// Options of `colmap fv_mst_matcher` (paper section 3.1): Fisher-vector image
// retrieval plus a maximum spanning tree, registered as --FvMstMatching.*.
#pragma once

#include <string>

#include "colmap_ext/util/enum_names.h"

namespace salientgs {

// Who matches the descriptors of the selected pairs (FvMstMatchingOptions::descriptor_matcher).
enum class DescriptorMatcher { kSalientgs, kColmap };
inline const auto& EnumNames(DescriptorMatcher) {
  static constexpr EnumName<DescriptorMatcher> kNames[] = {{DescriptorMatcher::kSalientgs, "salientgs"},
                                                           {DescriptorMatcher::kColmap, "colmap"}};
  return kNames;
}

struct FvMstMatchingOptions {
  // Number of diagonal Gaussian components M of the visual vocabulary.
  int num_components = 64;
  // k: nearest neighbours (by Fisher-vector inner product) kept per image.
  int num_neighbors = 20;
  // At most this many SIFT descriptors per image are encoded (seeded random
  // subset when an image has more); bounds the encoding cost per image.
  int descriptors_per_image = 1000;
  // At most this many descriptors (drawn evenly from all images) train PCA and
  // the GMM; the vocabulary does not need more, and EM cost grows with it.
  int max_training_descriptors = 64000;
  // Maximum number of EM iterations of the GMM (k-means initialised).
  int gmm_max_iterations = 25;
  // PCA of the RootSIFT descriptors to this many dimensions before the GMM
  // (0 = keep all 128). Decorrelating helps the diagonal GMM; see
  // docs/benchmarks.md for the measurement behind the default.
  int pca_dims = 64;
  // Exact inner-product search (FAISS IndexFlatIP) up to this many images,
  // approximate search (FAISS IndexHNSWFlat) above. With 8192-dimensional
  // vectors the exact BLAS search is much cheaper than building HNSW at the
  // sizes we measured (docs/benchmarks.md), hence the high default.
  int exact_search_max_images = 20000;
  // HNSW search breadth (efSearch) of the approximate index; larger = closer
  // to exact, slower.
  int hnsw_ef_search = 128;
  // Per image, up to this many more pairs beyond the k-NN pairs and the
  // spanning tree: its most similar images among the num_neighbors +
  // extra_edges_per_image nearest (symmetrised) that are not paired yet, images
  // taken in name order; 0 = off. The released reference densifies its
  // spanning forest this way (3 per image).
  int extra_edges_per_image = 3;
  // Extra pairs between each image and the next `sequential_overlap` images
  // in name order (video-like input); 0 = off.
  int sequential_overlap = 0;
  // Seed of every random choice (descriptor sampling, GMM initialisation).
  int seed = 42;
  // Only write the pair list; do not match.
  bool pairs_only = false;
  // Who matches the descriptors of the selected pairs (COLMAP verifies either way):
  // salientgs: our matcher (colmap_ext/matching: COLMAP 3.8's CPU matches,
  //   found ~10x faster), then `matches_importer` only verifies;
  // colmap: COLMAP's `matches_importer` matches and verifies.
  // Either way COLMAP's verification does the guided re-matching
  // (--SiftMatching.guided_matching).
  DescriptorMatcher descriptor_matcher = DescriptorMatcher::kSalientgs;
  // Where the pair list is written; empty = "<database_path>.fv_mst_pairs.txt".
  std::string pair_list_path;
  // Threads for encoding and search (-1 = all cores).
  int num_threads = -1;

  bool Check() const;
};

}  // namespace salientgs
