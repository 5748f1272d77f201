# The `colmap` front-end: our commands in-process, every other one forwarded to COLMAP.
salientgs_add_library(colmap_ext_exe
  SRCS command_registry.cc fv_mst_matcher.cc first_order_mapper.cc gs_train.cc gs_train_option_registration.cc
       fv_mst_matching_option_registration.cc
       salientgs.cc
       pipeline_photos.cc pipeline_report.cc pipeline_stages.cc report_html.cc report_options.cc report_sections.cc
       report_viewer.cc
       synthesize_scene.cc evaluate_poses.cc
  PUBLIC_LINK colmap_ext_controllers colmap_ext_io colmap_ext_global_sfm_evaluation
              colmap_ext_synthetic colmap_ext_retrieval colmap_ext_global_sfm gs_trainer)
# report.html's splat viewer, bundled from npm packages (report_viewer/).
add_subdirectory(report_viewer)

add_executable(colmap_frontend colmap.cc)
target_link_libraries(colmap_frontend PRIVATE colmap_ext_exe)
set_target_properties(colmap_frontend PROPERTIES OUTPUT_NAME colmap)
if(TARGET report_viewer_js)
  add_dependencies(colmap_frontend report_viewer_js)  # salientgs copies it into each report
endif()
# A marker beside the binary so another copy of the front-end never mistakes it for the real COLMAP.
add_custom_command(TARGET colmap_frontend POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E touch $<TARGET_FILE:colmap_frontend>.salientgs)
install(TARGETS colmap_frontend RUNTIME DESTINATION bin)
install(FILES $<TARGET_FILE:colmap_frontend>.salientgs DESTINATION bin)
