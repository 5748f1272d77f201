salientgs_add_test(NAME cuda/device_test SRCS device_test.cc LINK gs_cuda_common LABELS gpu)
# CPU (double, the specification) vs CUDA parity of every kernel family; skip without a GPU.
if(SALIENTGS_CUDA_ENABLED)
  salientgs_add_test(NAME cuda/cuda_backend_test SRCS cuda_backend_test.cc LINK gs_trainer LABELS gpu)
  salientgs_add_test(NAME cuda/kernel_parity_test SRCS kernel_parity_test.cc LINK gs_trainer LABELS gpu)
endif()

# cuda/ includes nothing of colmap_ext but salientgs_base's logging.
salientgs_add_layer_refusal_test(cuda/layer_check_refuses_colmap_ext_include gs_cuda_common
  layer_fixture/common_includes_util.h
  "common_includes_util.h: #include \"colmap_ext/util/file.h\" \\(colmap_ext_util, which gs_cuda_common")
