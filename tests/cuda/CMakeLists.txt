salientgs_add_test(NAME cuda/device_test SRCS device_test.cc LINK gs_cuda_common LABELS gpu)
