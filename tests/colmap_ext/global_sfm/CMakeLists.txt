# tests for colmap_ext/global_sfm
salientgs_add_test(NAME global_sfm/geometry_test SRCS geometry_test.cc
  LINK colmap_ext_global_sfm_geometry TIMEOUT 60)
salientgs_add_test(NAME global_sfm/rotation_averaging_test SRCS rotation_averaging_test.cc
  LINK colmap_ext_global_sfm_rotation TIMEOUT 60)
salientgs_add_test(NAME global_sfm/tracks_test SRCS tracks_test.cc
  LINK colmap_ext_global_sfm_tracks TIMEOUT 60)
salientgs_add_test(NAME global_sfm/pose_evaluation_test SRCS pose_evaluation_test.cc
  LINK colmap_ext_global_sfm_evaluation TIMEOUT 60)
salientgs_add_test(NAME global_sfm/first_order_mapper_test SRCS first_order_mapper_test.cc
  LINK colmap_ext_global_sfm colmap_ext_synthetic TIMEOUT 300)
# Renders an orbit and runs the real COLMAP's SIFT + exhaustive matching on it (skipped without COLMAP).
salientgs_add_test(NAME global_sfm/orbit_test SRCS orbit_test.cc
  LINK colmap_ext_global_sfm colmap_ext_synthetic colmap_ext_controllers LABELS integration TIMEOUT 600)
salientgs_add_test(NAME global_sfm/real_data_test SRCS real_data_test.cc
  LINK colmap_ext_global_sfm colmap_ext_controllers LABELS shared_data TIMEOUT 900)
salientgs_add_test(NAME global_sfm/resection_test SRCS resection_test.cc
  LINK colmap_ext_global_sfm colmap_ext_synthetic TIMEOUT 120)
salientgs_add_test(NAME global_sfm/bad_input_test SRCS bad_input_test.cc
  LINK colmap_ext_exe colmap_ext_global_sfm colmap_ext_synthetic TIMEOUT 300)
salientgs_add_test(NAME global_sfm/bundle_adjustment_test SRCS bundle_adjustment_test.cc
  LINK colmap_ext_global_sfm colmap_ext_synthetic TIMEOUT 120)
salientgs_add_test(NAME global_sfm/pair_reductions_test SRCS pair_reductions_test.cc
  LINK colmap_ext_global_sfm_reductions TIMEOUT 60)
# CPU vs CUDA parity of the per-pair reductions; skips without CUDA or a GPU.
salientgs_add_test(NAME global_sfm/pair_reductions_gpu_test SRCS pair_reductions_gpu_test.cc
  LINK colmap_ext_global_sfm_reductions LABELS gpu TIMEOUT 120)
salientgs_add_test(NAME global_sfm/intrinsics_test SRCS intrinsics_test.cc
  LINK colmap_ext_global_sfm_intrinsics colmap_ext_global_sfm_geometry TIMEOUT 60)
salientgs_add_test(NAME global_sfm/view_graph_test SRCS view_graph_test.cc
  LINK colmap_ext_global_sfm_geometry TIMEOUT 60)
salientgs_add_test(NAME global_sfm/relative_translation_test SRCS relative_translation_test.cc
  LINK colmap_ext_global_sfm colmap_ext_synthetic TIMEOUT 120)
salientgs_add_test(NAME global_sfm/epipolar_adjustment_test SRCS epipolar_adjustment_test.cc
  LINK colmap_ext_global_sfm_epipolar TIMEOUT 60)
salientgs_add_test(NAME global_sfm/reprojection_cost_test SRCS reprojection_cost_test.cc
  LINK Ceres::ceres Eigen3::Eigen TIMEOUT 60)
# Development driver (not a test): bundle adjustment of a saved pre-BA model.
add_executable(bundle_adjustment_driver bundle_adjustment_driver.cc)
set_target_properties(bundle_adjustment_driver PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(bundle_adjustment_driver PRIVATE colmap_ext_global_sfm)
salientgs_add_test(NAME global_sfm/relative_pose_test SRCS relative_pose_test.cc
  LINK colmap_ext_global_sfm_intrinsics colmap_ext_global_sfm_geometry TIMEOUT 60)

# In a folder of several libraries, each is held to its own links.
salientgs_add_layer_refusal_test(global_sfm/layer_check_refuses_wrong_way_include colmap_ext_global_sfm_rotation
  layer_fixture/rotation_includes_bundle.h
  "rotation_includes_bundle.h: #include \"colmap_ext/global_sfm/bundle_adjustment.h\" \\(colmap_ext_global_sfm_bundle, which colmap_ext_global_sfm_rotation")
