# Device code only: kernels and thin launchers. Headers in cuda/include compile without nvcc.
# One static library per kernel family; `gs_cuda` bundles them for gs_trainer_render.
if(SALIENTGS_CUDA_ENABLED)
  salientgs_add_library(gs_cuda_common
    SRCS common/device.cu
    PUBLIC_LINK salientgs_base CUDA::cudart)

  # --use_fast_math is NOT used: __expf is opted into where the design allows it (rasterizer),
  # everything else keeps IEEE division/sqrt so the CPU-vs-GPU parity tolerances hold.
  set(GS_CUDA_FLAGS $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo>)

  salientgs_add_library(gs_cuda_raster
    SRCS raster/projection_fwd.cu raster/projection_bwd.cu raster/sh_fwd.cu raster/sh_bwd.cu
         raster/tile_binning.cu raster/rasterize_fwd.cu raster/rasterize_bwd.cu
         raster/rasterize_importance.cu
    PUBLIC_LINK gs_cuda_common)
  salientgs_add_library(gs_cuda_loss
    SRCS loss/l1_loss.cu loss/ssim_fwd.cu loss/ssim_bwd.cu loss/reprojection_loss.cu
    PUBLIC_LINK gs_cuda_common)
  salientgs_add_library(gs_cuda_optim
    SRCS optim/adam.cu optim/numeric_guard.cu
    PUBLIC_LINK gs_cuda_common)
  salientgs_add_library(gs_cuda_mcmc
    SRCS mcmc/position_noise.cu mcmc/population_update.cu
    PUBLIC_LINK gs_cuda_common)
  foreach(lib gs_cuda_raster gs_cuda_loss gs_cuda_optim gs_cuda_mcmc)
    target_compile_options(${lib} PRIVATE ${GS_CUDA_FLAGS})
  endforeach()

  add_library(gs_cuda INTERFACE)
  target_link_libraries(gs_cuda INTERFACE gs_cuda_raster gs_cuda_loss gs_cuda_optim gs_cuda_mcmc)
else()
  salientgs_add_library(gs_cuda_common
    SRCS common/device_stub.cc
    PUBLIC_LINK salientgs_base)
endif()

# Per-pair reductions of the first-order mapper (colmap_ext/global_sfm/pair_reductions.h);
# without CUDA a stub with the same API that throws (never called: the mapper checks first).
if(SALIENTGS_CUDA_ENABLED)
  salientgs_add_library(gs_cuda_sfm
    SRCS sfm/pair_reducer.cu sfm/epipolar_forms.cu sfm/translation_forms.cu
    PUBLIC_LINK gs_cuda_common)
  target_compile_options(gs_cuda_sfm PRIVATE ${GS_CUDA_FLAGS})
else()
  salientgs_add_library(gs_cuda_sfm
    SRCS sfm/sfm_stub.cc
    PUBLIC_LINK salientgs_base)
endif()
