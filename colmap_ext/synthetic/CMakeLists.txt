# Synthetic scenes with known ground truth (tests, benchmarks, the demo):
# database-level (synthetic_database.h) and rendered images (synthetic_scene.h).
salientgs_add_library(colmap_ext_synthetic
  SRCS camera_placement.cc
       synthetic_database.cc synthetic_database_writer.cc synthetic_descriptors.cc synthetic_pairs.cc
       procedural_texture.cc scene_geometry.cc ray_renderer.cc
       synthetic_scene.cc synthetic_scene_writer.cc
  PUBLIC_LINK colmap_ext_io colmap_ext_util Eigen3::Eigen OpenMP::OpenMP_CXX)
# Held to its links: its includes and a program linked with them alone (cmake/SalientgsHelpers.cmake).
salientgs_check_layer(colmap_ext_synthetic .)
