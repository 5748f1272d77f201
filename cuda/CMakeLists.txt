# Device code only: kernels and thin launchers. Headers in cuda/include compile without nvcc.
# One static library per kernel family; `gs_cuda` bundles them for gs_trainer_render.
# Each family owns its folder and its API headers in include/; gs_cuda_common owns the
# launch check, the device queries and buffers, and the types and thresholds that the
# families and the CPU reference share. cuda/ links nothing of ours but salientgs_base.
set(GS_CUDA_COMMON_HEADERS include/gs_cuda/cuda_check.h include/gs_cuda/device.h include/gs_cuda/device_buffer.h
                           include/gs_cuda/raster_config.h include/gs_cuda/raster_types.h)
set(GS_CUDA_SFM_HEADERS include/gs_cuda/sfm.h include/gs_cuda/sfm_math.h)
if(SALIENTGS_CUDA_ENABLED)
  salientgs_add_library(gs_cuda_common
    SRCS common/device.cu
    HEADERS ${GS_CUDA_COMMON_HEADERS}
    PUBLIC_LINK salientgs_base CUDA::cudart)

  # --use_fast_math is NOT used: __expf is opted into where the design allows it (rasterizer),
  # everything else keeps IEEE division/sqrt so the CPU-vs-GPU parity tolerances hold.
  set(GS_CUDA_FLAGS $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo>)

  salientgs_add_library(gs_cuda_raster
    SRCS raster/projection_fwd.cu raster/projection_bwd.cu raster/sh_fwd.cu raster/sh_bwd.cu
         raster/tile_binning.cu raster/rasterize_fwd.cu raster/rasterize_bwd.cu
         raster/rasterize_importance.cu
    HEADERS include/gs_cuda/projection.h include/gs_cuda/rasterize.h include/gs_cuda/sh.h
            include/gs_cuda/tile_binning.h
    PUBLIC_LINK gs_cuda_common)
  salientgs_add_library(gs_cuda_loss
    SRCS loss/l1_loss.cu loss/ssim_fwd.cu loss/ssim_bwd.cu loss/reprojection_loss.cu
    HEADERS include/gs_cuda/loss.h
    PUBLIC_LINK gs_cuda_common)
  salientgs_add_library(gs_cuda_optim
    SRCS optim/adam.cu optim/numeric_guard.cu
    HEADERS include/gs_cuda/adam.h include/gs_cuda/numeric_guard.h
    PUBLIC_LINK gs_cuda_common)
  salientgs_add_library(gs_cuda_mcmc
    SRCS mcmc/position_noise.cu mcmc/population_update.cu
    HEADERS include/gs_cuda/mcmc.h
    PUBLIC_LINK gs_cuda_common)
  foreach(lib gs_cuda_raster gs_cuda_loss gs_cuda_optim gs_cuda_mcmc)
    target_compile_options(${lib} PRIVATE ${GS_CUDA_FLAGS})
  endforeach()

  add_library(gs_cuda INTERFACE)
  target_link_libraries(gs_cuda INTERFACE gs_cuda_raster gs_cuda_loss gs_cuda_optim gs_cuda_mcmc)
else()
  salientgs_add_library(gs_cuda_common
    SRCS common/device_stub.cc
    HEADERS ${GS_CUDA_COMMON_HEADERS}
    PUBLIC_LINK salientgs_base)
endif()

# Per-pair reductions of the first-order mapper (colmap_ext/global_sfm/pair_reductions.h);
# without CUDA a stub with the same API that throws (never called: the mapper checks first).
if(SALIENTGS_CUDA_ENABLED)
  salientgs_add_library(gs_cuda_sfm
    SRCS sfm/pair_reducer.cu sfm/epipolar_forms.cu sfm/translation_forms.cu
    HEADERS ${GS_CUDA_SFM_HEADERS}
    PUBLIC_LINK gs_cuda_common)
  target_compile_options(gs_cuda_sfm PRIVATE ${GS_CUDA_FLAGS})
else()
  salientgs_add_library(gs_cuda_sfm
    SRCS sfm/sfm_stub.cc
    HEADERS ${GS_CUDA_SFM_HEADERS}
    PUBLIC_LINK gs_cuda_common)
endif()

salientgs_check_layer(gs_cuda_common common)
salientgs_check_layer(gs_cuda_sfm sfm)
if(SALIENTGS_CUDA_ENABLED)
  foreach(family raster loss optim mcmc)
    salientgs_check_layer(gs_cuda_${family} ${family})
  endforeach()
  # Without nvcc the families that claim the other launcher headers do not exist.
  salientgs_require_claimed_headers(include/gs_cuda)
endif()
