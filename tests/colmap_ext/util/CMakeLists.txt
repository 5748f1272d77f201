salientgs_add_test(NAME colmap_ext/util/file_test SRCS file_test.cc LINK colmap_ext_util)
salientgs_add_test(NAME colmap_ext/util/subprocess_test SRCS subprocess_test.cc LINK colmap_ext_util)
salientgs_add_test(NAME colmap_ext/util/bitmap_test SRCS bitmap_test.cc LINK colmap_ext_util)
