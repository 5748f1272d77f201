# tests for colmap_ext/retrieval
foreach(name descriptor_sampling_test pca_test fisher_vector_test knn_index_test view_graph_test
             fv_retrieval_test pair_list_test pair_selection_test)
  salientgs_add_test(NAME colmap_ext/retrieval/${name} SRCS ${name}.cc LINK colmap_ext_retrieval_core)
endforeach()
# The command body on small synthetic databases (no COLMAP needed except for one case).
salientgs_add_test(NAME colmap_ext/retrieval/fv_mst_matching_test SRCS fv_mst_matching_test.cc
  LINK colmap_ext_retrieval colmap_ext_exe)
# Real photos: four scenes as one 40-image collection, COLMAP CPU SIFT + matching + mapper (minutes).
salientgs_add_test(NAME colmap_ext/retrieval/fv_mst_collection_test SRCS fv_mst_collection_test.cc
  LINK colmap_ext_retrieval LABELS slow TIMEOUT 1800)
# Benchmark driver used by scripts/benchmark/fv_mst_retrieval.sh (not a test).
add_executable(fv_mst_benchmark fv_mst_benchmark.cc)
target_link_libraries(fv_mst_benchmark PRIVATE colmap_ext_retrieval colmap_ext_exe glog::glog)
set_target_properties(fv_mst_benchmark PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
