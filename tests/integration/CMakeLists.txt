# End-to-end tests that drive the real COLMAP 3.8 binary (skipped without it).
salientgs_add_test(NAME integration/colmap_pipeline_test
  SRCS colmap_pipeline_test.cc colmap_pipeline_fixture.cc pose_alignment.cc
  LINK colmap_ext_synthetic colmap_ext_controllers colmap_ext_matching colmap_ext_retrieval
  LABELS integration TIMEOUT 900)
# Drives the built front-end binary, so it must be built first.
salientgs_add_test(NAME integration/synthesize_scene_command_test
  SRCS synthesize_scene_command_test.cc
  LINK colmap_ext_io colmap_ext_util
  LABELS integration TIMEOUT 300)
add_dependencies(test_integration_synthesize_scene_command_test colmap_frontend)
