# The first-order global mapper: one library per concern, and the
# umbrella target colmap_ext_global_sfm that the front-end links.
salientgs_add_library(colmap_ext_global_sfm_geometry
  SRCS geometry.cc view_graph.cc
  HEADERS graph_utils.h
  PUBLIC_LINK Eigen3::Eigen OpenMP::OpenMP_CXX colmap_ext_io colmap_ext_util)
salientgs_add_library(colmap_ext_global_sfm_view_graph
  SRCS view_graph_io.cc
  PUBLIC_LINK colmap_ext_global_sfm_geometry colmap_ext_io)
salientgs_add_library(colmap_ext_global_sfm_intrinsics
  SRCS intrinsics.cc relative_pose.cc
  PUBLIC_LINK colmap_ext_global_sfm_geometry)
salientgs_add_library(colmap_ext_global_sfm_rotation
  SRCS rotation_averaging.cc
  PUBLIC_LINK colmap_ext_global_sfm_geometry)
salientgs_add_library(colmap_ext_global_sfm_tracks
  SRCS tracks.cc
  PUBLIC_LINK colmap_ext_global_sfm_geometry)
# Per-pair reductions over matches: CPU (OpenMP) or cuda/sfm (gs_cuda_sfm is a
# throwing stub without CUDA).
salientgs_add_library(colmap_ext_global_sfm_reductions
  SRCS pair_reductions.cc
  HEADERS sfm_device.h
  PUBLIC_LINK colmap_ext_global_sfm_geometry gs_cuda_sfm gs_cuda_common)
salientgs_add_library(colmap_ext_global_sfm_translation
  SRCS relative_translation.cc translation_averaging.cc global_positioning.cc
  HEADERS bata_cost.h
  PUBLIC_LINK colmap_ext_global_sfm_reductions colmap_ext_global_sfm_tracks Ceres::ceres)
salientgs_add_library(colmap_ext_global_sfm_epipolar
  SRCS epipolar_adjustment.cc
  PUBLIC_LINK colmap_ext_global_sfm_reductions Ceres::ceres)
salientgs_add_library(colmap_ext_global_sfm_triangulation
  SRCS triangulation.cc
  PUBLIC_LINK colmap_ext_global_sfm_tracks colmap_ext_io)
# Stage 9b: resection of the images the global stages left out.
salientgs_add_library(colmap_ext_global_sfm_resection
  SRCS absolute_pose.cc resection.cc
  PUBLIC_LINK colmap_ext_global_sfm_triangulation)
salientgs_add_library(colmap_ext_global_sfm_bundle
  SRCS bundle_adjustment.cc
  HEADERS reprojection_cost.h
  PUBLIC_LINK colmap_ext_io colmap_ext_util Ceres::ceres OpenMP::OpenMP_CXX)
# Pose accuracy of a model against a ground truth: the front-end's `colmap evaluate_poses`.
salientgs_add_library(colmap_ext_global_sfm_evaluation
  SRCS pose_evaluation.cc
  PUBLIC_LINK colmap_ext_global_sfm_geometry colmap_ext_io)
salientgs_add_library(colmap_ext_global_sfm
  SRCS first_order_mapper.cc point_colors.cc
  PUBLIC_LINK colmap_ext_global_sfm_view_graph colmap_ext_global_sfm_intrinsics colmap_ext_global_sfm_rotation
              colmap_ext_global_sfm_tracks colmap_ext_global_sfm_translation colmap_ext_global_sfm_epipolar
              colmap_ext_global_sfm_triangulation colmap_ext_global_sfm_resection colmap_ext_global_sfm_bundle
              colmap_ext_global_sfm_evaluation)

salientgs_require_claimed_headers(.)
foreach(part geometry view_graph intrinsics rotation tracks reductions translation epipolar triangulation
             resection bundle evaluation)
  salientgs_check_layer(colmap_ext_global_sfm_${part})
endforeach()
salientgs_check_layer(colmap_ext_global_sfm)
