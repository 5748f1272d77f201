#include "colmap_ext/exe/fv_mst_matching_option_registration.h"

#include <string>

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/retrieval/fv_mst_options.h"

namespace salientgs {

void RegisterFvMstMatchingOptions(OptionManager* om, FvMstMatchingOptions* o) {
  const std::string s = "FvMstMatching.";
  om->AddDefaultOption(s + "num_components", &o->num_components, "GMM components M of the Fisher vectors");
  om->AddDefaultOption(s + "num_neighbors", &o->num_neighbors, "k: most similar images paired with each image");
  om->AddDefaultOption(s + "descriptors_per_image", &o->descriptors_per_image,
                       "SIFT descriptors encoded per image (seeded random subset)");
  om->AddDefaultOption(s + "max_training_descriptors", &o->max_training_descriptors,
                       "descriptors training PCA and the GMM, drawn evenly from all images");
  om->AddDefaultOption(s + "gmm_max_iterations", &o->gmm_max_iterations, "EM iterations of the GMM");
  om->AddDefaultOption(s + "pca_dims", &o->pca_dims, "PCA dimensions of RootSIFT before the GMM (0 = none)");
  om->AddDefaultOption(s + "exact_search_max_images", &o->exact_search_max_images,
                       "exact FAISS search up to this many images, HNSW above");
  om->AddDefaultOption(s + "hnsw_ef_search", &o->hnsw_ef_search, "HNSW search breadth (approximate index)");
  om->AddDefaultOption(s + "extra_edges_per_image", &o->extra_edges_per_image,
                       "per image, up to N more of its most similar images beyond k-NN + spanning tree (0 = off)");
  om->AddDefaultOption(s + "sequential_overlap", &o->sequential_overlap,
                       "extra pairs with the next N images in name order (video; 0 = off)");
  om->AddDefaultOption(s + "seed", &o->seed, "random seed (sampling, GMM initialisation)");
  om->AddDefaultOption(s + "pairs_only", &o->pairs_only, "only write the pair list, do not match");
  om->AddEnumOption(s + "descriptor_matcher", &o->descriptor_matcher,
                    "who matches the pairs' descriptors (COLMAP verifies either way)");
  om->AddDefaultOption(s + "pair_list_path", &o->pair_list_path,
                       "pair list output (default: <database folder>/fv_mst_pairs.txt)");
  om->AddDefaultOption(s + "num_threads", &o->num_threads, "CPU threads (-1 = all)");
}

}  // namespace salientgs
