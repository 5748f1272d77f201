# libFuzzer targets for the model readers (built only with -DSALIENTGS_FUZZ=ON and clang).
foreach(reader cameras images points3d)
  salientgs_add_fuzzer(fuzz_read_${reader}_bin SRCS fuzz_read_${reader}_bin.cc LINK colmap_ext_io)
endforeach()
salientgs_add_fuzzer(fuzz_read_model_text SRCS fuzz_read_model_text.cc LINK colmap_ext_io)
