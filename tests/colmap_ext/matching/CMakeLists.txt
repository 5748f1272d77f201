# tests for colmap_ext/matching
foreach(name sift_matcher_test pair_matching_test)
  salientgs_add_test(NAME colmap_ext/matching/${name} SRCS ${name}.cc LINK colmap_ext_matching)
endforeach()
