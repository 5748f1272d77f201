# Gaussian-splatting trainer (host side; device code lives in cuda/).
#   scene/    training scene from a COLMAP model, Gaussian initialisation
#   render/   the Backend interface, its CPU reference (render/cpu/*.h math) and the CUDA backend
#   strategy/ 3DGS-MCMC population management behind a GaussianSampler
#   optim/    learning-rate schedules, the camera refinements' small Adam
#   pose/     joint pose refinement: SE(3) tangent corrections and their Adam; intrinsics refinement
#   io/       PLY and checkpoint files
#   train/    options, training loop, evaluation
set(GS_TRAINER_SRCS
  io/checkpoint.cc
  io/ply_io.cc
  pose/intrinsics_refiner.cc
  pose/pose_refiner.cc
  pose/se3.cc
  render/backend.cc
  render/cpu_backend.cc
  scene/gaussian_init.cc
  scene/training_scene.cc
  strategy/gaussian_sampler.cc
  strategy/importance_pass.cc
  strategy/importance_sampler.cc
  strategy/importance_scores.cc
  strategy/mcmc_strategy.cc
  train/gs_train.cc
  train/gs_train_options.cc
  train/importance_guidance.cc
  train/metrics.cc
  train/trainer.cc
)
if(SALIENTGS_CUDA_ENABLED AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/cuda_backend.cc)
  list(APPEND GS_TRAINER_SRCS render/cuda_backend.cc)
endif()
salientgs_add_library(gs_trainer
  SRCS ${GS_TRAINER_SRCS}
  PUBLIC_LINK colmap_ext_controllers colmap_ext_io gs_cuda_common Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE_LINK salientgs_stb PNG::PNG)
if(SALIENTGS_CUDA_ENABLED)
  target_compile_definitions(gs_trainer PUBLIC SALIENTGS_CUDA_ENABLED)
  target_link_libraries(gs_trainer PUBLIC gs_cuda)
endif()
