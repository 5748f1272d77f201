# fv_mst_matcher's retrieval (paper section 3.1).
# colmap_ext_retrieval_core: sampling, PCA, GMM + Fisher vectors (VLFeat), k-NN
#   (FAISS), view graph + maximum spanning tree (Boost.Graph), pair list; it takes SIFT
#   descriptors in memory (colmap_ext_io's feature types) and reads no database.
# colmap_ext_retrieval_matching: the database-facing command body (reads SIFT from
#   the COLMAP database, matches the pairs (colmap_ext/matching), runs COLMAP's
#   matches_importer to verify them, reads the verified pairs).
# colmap_ext_retrieval: the umbrella target the front-end links.
salientgs_add_library(colmap_ext_retrieval_core
  SRCS descriptor_sampling.cc fisher_vector.cc fv_mst_options.cc fv_retrieval.cc gmm.cc
       knn_index.cc pair_list.cc pair_selection.cc pca.cc view_graph.cc
  PUBLIC_LINK colmap_ext_io colmap_ext_util Eigen3::Eigen
  PRIVATE_LINK salientgs_vlfeat faiss Boost::graph OpenMP::OpenMP_CXX)

salientgs_add_library(colmap_ext_retrieval_matching
  SRCS collection_reader.cc fv_mst_matching.cc
  PUBLIC_LINK colmap_ext_retrieval_core colmap_ext_io colmap_ext_controllers colmap_ext_matching)

add_library(colmap_ext_retrieval INTERFACE)
target_link_libraries(colmap_ext_retrieval INTERFACE colmap_ext_retrieval_core colmap_ext_retrieval_matching)

salientgs_require_claimed_headers(.)
salientgs_check_layer(colmap_ext_retrieval_core)
salientgs_check_layer(colmap_ext_retrieval_matching)
