#include "colmap_ext/retrieval/fv_mst_options.h"

#include "colmap_ext/util/logging.h"

namespace salientgs {

bool FvMstMatchingOptions::Check() const {
  CHECK_OPTION_GE(num_components, 1);
  CHECK_OPTION_GE(num_neighbors, 1);
  CHECK_OPTION_GE(descriptors_per_image, 1);
  CHECK_OPTION_GE(max_training_descriptors, num_components);
  CHECK_OPTION_GE(gmm_max_iterations, 1);
  CHECK_OPTION_GE(pca_dims, 0);
  CHECK_OPTION_LE(pca_dims, 128);
  CHECK_OPTION_GE(exact_search_max_images, 0);
  CHECK_OPTION_GE(hnsw_ef_search, 1);
  CHECK_OPTION_GE(extra_edges_per_image, 0);
  CHECK_OPTION_GE(sequential_overlap, 0);
  CHECK_OPTION(num_threads, num_threads == -1 || num_threads >= 1);
  CHECK_OPTION_ENUM(descriptor_matcher);
  return true;
}

}  // namespace salientgs
