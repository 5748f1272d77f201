# tests for colmap_ext/synthetic
salientgs_add_test(NAME synthetic/synthetic_database_test SRCS synthetic_database_test.cc
  LINK colmap_ext_synthetic TIMEOUT 300)
salientgs_add_test(NAME synthetic/synthetic_scene_test SRCS synthetic_scene_test.cc
  LINK colmap_ext_synthetic TIMEOUT 300)
salientgs_add_test(NAME synthetic/scene_geometry_test SRCS scene_geometry_test.cc
  LINK colmap_ext_synthetic TIMEOUT 120)
