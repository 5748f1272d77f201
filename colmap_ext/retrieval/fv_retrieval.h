// The in-memory retrieval pipeline of fv_mst_matcher (paper section 3.1):
// descriptor sampling -> RootSIFT (+ PCA) -> GMM -> improved Fisher vectors ->
// FAISS k-NN -> symmetrised graph + maximum spanning tree (+ extra edges per
// image) -> pairs.
// Reads no files; fv_mst_matching.h feeds it from a COLMAP database.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/io/features.h"
#include "colmap_ext/retrieval/fv_mst_options.h"
#include "colmap_ext/retrieval/pair_selection.h"

namespace salientgs {

struct RetrievalTimings {
  double sampling_s = 0;  // descriptor sampling + RootSIFT
  double pca_s = 0;
  double gmm_s = 0;
  double encoding_s = 0;  // Fisher vectors
  double knn_s = 0;       // FAISS index + search
  double graph_s = 0;     // components, bridges, spanning tree, extra edges, sequential pairs
  double Total() const { return sampling_s + pca_s + gmm_s + encoding_s + knn_s + graph_s; }
};

struct RetrievalResult {
  // image1/image2 index the input list (images without features never appear).
  std::vector<SelectedPair> pairs;
  PairSelectionStats stats;  // counts over the images that have features
  RetrievalTimings timings;
  std::vector<int> skipped_images;  // inputs with no descriptors
  int descriptor_dims = 0;          // after PCA
  double pca_explained_variance = 1;
  int fisher_vector_dims = 0;
  int num_training_descriptors = 0;
};

// `descriptors[i]` are image i's SIFT descriptors as COLMAP stores them (may be
// a sample already: sampling is idempotent); `names[i]` orders images for
// sequential pairs. Images with no descriptors are skipped with a warning.
// Throws salientgs::Error when fewer than two images have descriptors.
RetrievalResult RetrieveImagePairs(const std::vector<FeatureDescriptors>& descriptors,
                                   const std::vector<std::string>& names,
                                   const FvMstMatchingOptions& options);

}  // namespace salientgs
