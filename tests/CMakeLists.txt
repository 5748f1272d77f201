# GoogleTest suites mirroring the source folders; CTest names are module/test.
add_library(salientgs_testing STATIC testing/testing.cc testing/gtest_main.cc)
target_link_libraries(salientgs_testing PUBLIC colmap_ext_controllers gs_cuda_common GTest::gtest glog::glog)
target_compile_definitions(salientgs_testing PRIVATE
  SALIENTGS_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}" SALIENTGS_BINARY_DIR_DEFAULT="${CMAKE_BINARY_DIR}")

# One precompiled header for every test program (salientgs_add_test): GoogleTest, Eigen and the
# standard headers most tests include, parsed once instead of once per test. A precompiled header
# serves only compilations with its flags, so the host is a program (-fPIE, as the tests) with
# OpenMP, which salientgs_add_test gives every test; a compilation it does not fit parses the
# headers itself (-Winvalid-pch says so).
if(SALIENTGS_TEST_PCH)
  add_executable(salientgs_test_pch testing/precompiled_host.cc)
  target_link_libraries(salientgs_test_pch PRIVATE GTest::gtest glog::glog Eigen3::Eigen OpenMP::OpenMP_CXX)
  target_precompile_headers(salientgs_test_pch PRIVATE
    <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry>
    <algorithm> <cmath> <cstdint> <fstream> <map> <random> <set> <string> <vector>)
  target_compile_options(salientgs_test_pch PRIVATE -Winvalid-pch)
endif()

# salientgs_add_layer_refusal_test(NAME LAYER FIXTURE EXPECT): the include half of LAYER's
# layer check (cmake/SalientgsCheckIncludes.cmake), run with LAYER's own rules (its links and
# the header map) on FIXTURE alone, a file of this folder that includes a header LAYER may not
# use; passes when the check refuses it with a message matching EXPECT.
function(salientgs_add_layer_refusal_test name layer fixture expect)
  get_target_property(layer_rules ${layer} SALIENTGS_LAYER_RULES)
  set(rules ${CMAKE_CURRENT_BINARY_DIR}/${layer}_refusal_rules.cmake)
  file(CONFIGURE OUTPUT ${rules} CONTENT
    "include(${layer_rules})\nset(FILES \"${CMAKE_CURRENT_SOURCE_DIR}/${fixture}\")\n" @ONLY)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DRULES=${rules} -P ${SALIENTGS_CHECK_INCLUDES_SCRIPT})
  set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${expect}")
endfunction()

add_subdirectory(colmap_ext)
add_subdirectory(cuda)
add_subdirectory(gs_trainer)
add_subdirectory(integration)
