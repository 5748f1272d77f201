// k-nearest-neighbour search over Fisher vectors by inner product (= cosine
// similarity, the vectors are unit-norm). FAISS stays inside knn_index.cc:
// IndexFlatIP (exact) up to a size threshold, IndexHNSWFlat above it.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/retrieval/fisher_vector.h"

namespace salientgs {

struct Neighbor {
  int index = -1;          // row in the searched matrix
  float similarity = 0.f;  // inner product
};

struct KnnSearchOptions {
  int num_neighbors = 20;             // k (capped at N - 1)
  int exact_search_max_images = 20000; // exact index up to this many rows
  int hnsw_m = 32;                    // HNSW graph degree
  int hnsw_ef_construction = 80;      // HNSW build breadth
  int hnsw_ef_search = 128;           // HNSW search breadth
  int num_threads = -1;               // -1 = all cores
};

struct KnnSearchResult {
  bool exact = true;                           // which index answered
  std::vector<std::vector<Neighbor>> neighbors;  // per row, best first, never itself
};

// Top-k neighbours of every row among the other rows. Ties are ordered by
// index; the result is deterministic (the HNSW graph is built single-threaded
// because FAISS's parallel insertion order is not).
KnnSearchResult FindNearestNeighbors(const FisherVectors& vectors, const KnnSearchOptions& options);

// Name of the index used for `num_rows` rows ("IndexFlatIP" or "IndexHNSWFlat").
std::string KnnIndexName(int num_rows, const KnnSearchOptions& options);

}  // namespace salientgs
