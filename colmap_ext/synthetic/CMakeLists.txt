# Synthetic scenes with known ground truth (tests, benchmarks, the demo).
salientgs_add_library(colmap_ext_synthetic
  SRCS camera_placement.cc synthetic_database.cc synthetic_database_writer.cc synthetic_descriptors.cc
  PUBLIC_LINK colmap_ext_io colmap_ext_util Eigen3::Eigen salientgs_stb
  PRIVATE_LINK OpenMP::OpenMP_CXX)
