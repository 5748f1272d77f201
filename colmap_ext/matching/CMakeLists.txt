# SIFT descriptor matching with COLMAP 3.8's CPU semantics, fast (int16 SIMD
# kernel), straight from and into the COLMAP database; COLMAP still verifies.
salientgs_add_library(colmap_ext_matching
  SRCS sift_matching_options.cc sift_matcher.cc pair_matching.cc
  PUBLIC_LINK colmap_ext_io colmap_ext_controllers
  PRIVATE_LINK OpenMP::OpenMP_CXX)
# Held to its links: its includes and a program linked with them alone (cmake/SalientgsHelpers.cmake).
salientgs_check_layer(colmap_ext_matching .)
