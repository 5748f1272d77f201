salientgs_add_test(NAME colmap_ext/exe/front_end_test SRCS front_end_test.cc LINK colmap_ext_util)
# The test drives the built binary.
add_dependencies(test_colmap_ext_exe_front_end_test colmap_frontend)
salientgs_add_test(NAME colmap_ext/exe/salientgs_test SRCS salientgs_test.cc LINK colmap_ext_io LABELS slow)
add_dependencies(test_colmap_ext_exe_salientgs_test colmap_frontend)
salientgs_add_test(NAME colmap_ext/exe/report_sections_test SRCS report_sections_test.cc LINK colmap_ext_exe)
salientgs_add_test(NAME colmap_ext/exe/option_registration_test SRCS option_registration_test.cc LINK colmap_ext_exe)
