# End-to-end tests that drive the real COLMAP 3.8 binary (skipped without it).
salientgs_add_test(NAME integration/colmap_pipeline_test
  SRCS colmap_pipeline_test.cc colmap_pipeline_fixture.cc
  LINK colmap_ext_synthetic colmap_ext_controllers
  LABELS integration TIMEOUT 900)
