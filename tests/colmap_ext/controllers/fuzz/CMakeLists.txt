# libFuzzer target for the INI reader of the option manager (only with -DSALIENTGS_FUZZ=ON and clang).
salientgs_add_fuzzer(fuzz_read_ini SRCS fuzz_read_ini.cc LINK colmap_ext_controllers)
