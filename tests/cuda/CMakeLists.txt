salientgs_add_test(NAME cuda/device_test SRCS device_test.cc LINK gs_cuda_common LABELS gpu)
# CPU (double, the specification) vs CUDA parity of every kernel family; skip without a GPU.
if(SALIENTGS_CUDA_ENABLED)
  salientgs_add_test(NAME cuda/cuda_backend_test SRCS cuda_backend_test.cc LINK gs_trainer LABELS gpu)
  salientgs_add_test(NAME cuda/kernel_parity_test SRCS kernel_parity_test.cc LINK gs_trainer LABELS gpu)
endif()
