# GoogleTest suites mirroring the source folders; CTest names are module/test.
add_library(salientgs_testing STATIC testing/testing.cc testing/gtest_main.cc)
target_link_libraries(salientgs_testing PUBLIC colmap_ext_controllers gs_cuda_common GTest::gtest glog::glog)
target_compile_definitions(salientgs_testing PRIVATE
  SALIENTGS_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}" SALIENTGS_BINARY_DIR_DEFAULT="${CMAKE_BINARY_DIR}")

add_subdirectory(colmap_ext)
add_subdirectory(cuda)
add_subdirectory(gs_trainer)
add_subdirectory(integration)
