# Device code only: kernels and thin launchers. Headers in cuda/include compile without nvcc.
if(SALIENTGS_CUDA_ENABLED)
  salientgs_add_library(gs_cuda_common
    SRCS common/device.cu
    PUBLIC_LINK colmap_ext_util CUDA::cudart)
else()
  salientgs_add_library(gs_cuda_common
    SRCS common/device_stub.cc
    PUBLIC_LINK colmap_ext_util)
endif()
