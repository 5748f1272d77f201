# tests for colmap_ext/io
add_library(salientgs_io_test_utils STATIC io_test_utils.cc)
target_link_libraries(salientgs_io_test_utils PUBLIC colmap_ext_io salientgs_testing GTest::gtest)

salientgs_add_test(NAME colmap_ext/io/camera_models_test SRCS camera_models_test.cc LINK colmap_ext_io)
salientgs_add_test(NAME colmap_ext/io/model_io_test SRCS model_io_test.cc LINK salientgs_io_test_utils)
salientgs_add_test(NAME colmap_ext/io/model_io_bad_input_test SRCS model_io_bad_input_test.cc
  LINK salientgs_io_test_utils)
salientgs_add_test(NAME colmap_ext/io/database_test SRCS database_test.cc LINK salientgs_io_test_utils)
salientgs_add_test(NAME colmap_ext/io/database_bad_input_test SRCS database_bad_input_test.cc
  LINK salientgs_io_test_utils)
salientgs_add_test(NAME colmap_ext/io/colmap_compat_test SRCS colmap_compat_test.cc
  LINK salientgs_io_test_utils LABELS colmap TIMEOUT 300)

add_subdirectory(fuzz)
