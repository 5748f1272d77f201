# libFuzzer targets for gs_train's readers (only with -DSALIENTGS_FUZZ=ON and clang).
salientgs_add_fuzzer(fuzz_read_checkpoint SRCS fuzz_read_checkpoint.cc LINK gs_trainer)
salientgs_add_fuzzer(fuzz_read_metrics SRCS fuzz_read_metrics.cc LINK gs_trainer)
