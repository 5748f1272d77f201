# Gaussian-splatting trainer (host side; device code lives in cuda/): one library per
# folder, each linking only the layers below it (docs/design/architecture.md):
#
#   train/     gs_trainer_train     options (a plain struct), training loop, evaluation
#   io/        gs_trainer_io        PLY and checkpoint files
#   pose/      gs_trainer_pose      joint pose refinement: SE(3) tangent corrections and their Adam;
#                                   intrinsics refinement
#   strategy/  gs_trainer_strategy  3DGS-MCMC population management behind a GaussianSampler
#   scene/     gs_trainer_scene     training scene from a COLMAP model, Gaussian initialisation
#   render/    gs_trainer_render    the Backend interface, its CPU reference (render/cpu/*.h math)
#                                   and the CUDA backend
#   optim/     gs_trainer_optim     learning-rate schedules, the camera refinements' small Adam
#                                   (headers only)
#
#   render <-- scene <-- strategy <-- io <-- train       (a <-- b: b links a)
#              scene <-- pose <-- train
#              optim <-- pose, train
#
# So render knows nothing of the scene, the strategy or the poses; the scene knows nothing of
# the poses or the strategy; pose and strategy know nothing of each other; only train sees
# everything. No layer links the option manager (colmap_ext_controllers): the trainer's
# options are a plain struct, and the command line is the front-end's
# (colmap_ext/exe/gs_train_option_registration.cc).
# salientgs_check_layer enforces the order: a file that includes a header of a layer its
# library does not link fails the build, and so does a call into one (each layer is linked
# alone, whole archive, into <layer>_link_check).
# `gs_trainer` bundles every layer for the front-end and the tests.

add_library(gs_trainer_optim INTERFACE)
target_link_libraries(gs_trainer_optim INTERFACE Eigen3::Eigen)

set(GS_TRAINER_RENDER_SRCS render/backend.cc render/cpu_backend.cc)
if(SALIENTGS_CUDA_ENABLED AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/cuda_backend.cc)
  list(APPEND GS_TRAINER_RENDER_SRCS render/cuda_backend.cc)
endif()
salientgs_add_library(gs_trainer_render
  SRCS ${GS_TRAINER_RENDER_SRCS}
  PUBLIC_LINK salientgs_base gs_cuda_common Eigen3::Eigen OpenMP::OpenMP_CXX)
if(SALIENTGS_CUDA_ENABLED)
  target_compile_definitions(gs_trainer_render PUBLIC SALIENTGS_CUDA_ENABLED)
  target_link_libraries(gs_trainer_render PUBLIC gs_cuda)
endif()

salientgs_add_library(gs_trainer_scene
  SRCS scene/gaussian_init.cc scene/training_scene.cc
  PUBLIC_LINK gs_trainer_render colmap_ext_io colmap_ext_util Eigen3::Eigen OpenMP::OpenMP_CXX)

salientgs_add_library(gs_trainer_strategy
  SRCS strategy/gaussian_sampler.cc strategy/importance_pass.cc strategy/importance_sampler.cc
       strategy/importance_scores.cc strategy/mcmc_strategy.cc
  PUBLIC_LINK gs_trainer_scene colmap_ext_util)

salientgs_add_library(gs_trainer_pose
  SRCS pose/intrinsics_refiner.cc pose/pose_refiner.cc pose/se3.cc
  PUBLIC_LINK gs_trainer_optim gs_trainer_scene colmap_ext_io Eigen3::Eigen)

salientgs_add_library(gs_trainer_io
  SRCS io/checkpoint.cc io/ply_io.cc
  PUBLIC_LINK gs_trainer_strategy
  PRIVATE_LINK colmap_ext_util)

salientgs_add_library(gs_trainer_train
  SRCS train/gs_train.cc train/gs_train_options.cc train/importance_guidance.cc train/metrics.cc
       train/trainer.cc
  PUBLIC_LINK gs_trainer_io gs_trainer_pose gs_trainer_strategy gs_trainer_scene gs_trainer_render
              gs_trainer_optim colmap_ext_io colmap_ext_util)

foreach(layer optim render scene strategy pose io train)
  salientgs_check_layer(gs_trainer_${layer} ${layer})
endforeach()

add_library(gs_trainer INTERFACE)
target_link_libraries(gs_trainer INTERFACE gs_trainer_train gs_trainer_io gs_trainer_pose gs_trainer_strategy
                                           gs_trainer_scene gs_trainer_render gs_trainer_optim)
