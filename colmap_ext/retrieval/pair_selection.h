// Which image pairs to match: k-NN by Fisher-vector similarity, plus a
// maximum spanning tree so the selection is connected (components of the k-NN
// graph are bridged by their most similar cross pairs first), plus optional
// extra edges per image and sequential pairs.
#pragma once

#include <cstdint>
#include <vector>

#include "colmap_ext/retrieval/fisher_vector.h"
#include "colmap_ext/retrieval/knn_index.h"

namespace salientgs {

// Why a pair was selected (bit flags; a pair can have several).
enum PairSource : uint8_t {
  kPairFromKnn = 1,
  kPairFromSpanningTree = 2,
  kPairFromBridge = 4,  // also in the spanning tree
  kPairFromSequential = 8,
  kPairFromExtraEdge = 16,
};

struct SelectedPair {
  int image1 = 0;  // image1 < image2, rows of the Fisher-vector matrix
  int image2 = 0;
  float similarity = 0.f;
  uint8_t sources = 0;
};

struct PairSelectionOptions {
  KnnSearchOptions knn;
  // Per image, up to this many most similar pairs beyond the k-NN pairs and the
  // spanning tree (StrongestExtraEdgesPerImage), drawn from a k-NN search that
  // is this much deeper; 0 = off.
  int extra_edges_per_image = 0;
  int sequential_overlap = 0;  // pairs (i, i+1..i+overlap) in `sequential_order`
};

struct PairSelectionStats {
  int num_images = 0;
  bool exact_search = true;
  int64_t num_pairs = 0;           // selected, unique
  int64_t num_knn_pairs = 0;       // symmetrised k-NN edges
  int64_t num_tree_edges = 0;      // maximum spanning tree edges
  int64_t num_tree_only_pairs = 0; // tree edges not among the k-NN edges (= bridges)
  int64_t num_extra_pairs = 0;     // extra edges per image (never k-NN or tree edges)
  int64_t num_sequential_only_pairs = 0;
  int components_before = 0;       // of the k-NN graph
  int components_after = 0;        // of the selection (1 unless no images)
};

// `sequential_order`: the rows in name order (used only with sequential_overlap).
// The result is sorted by (image1, image2). `knn_seconds` (optional) gets the
// time spent in the FAISS index.
std::vector<SelectedPair> SelectImagePairs(const FisherVectors& vectors,
                                           const std::vector<int>& sequential_order,
                                           const PairSelectionOptions& options,
                                           PairSelectionStats* stats, double* knn_seconds = nullptr);

}  // namespace salientgs
