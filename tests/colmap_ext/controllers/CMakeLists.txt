salientgs_add_test(NAME colmap_ext/controllers/option_manager_test SRCS option_manager_test.cc
  LINK colmap_ext_controllers)
salientgs_add_test(NAME colmap_ext/controllers/colmap_runner_test SRCS colmap_runner_test.cc
  LINK colmap_ext_controllers)
add_subdirectory(fuzz)
