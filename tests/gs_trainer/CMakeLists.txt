# tests for gs_trainer (CPU; fast). GPU parity tests live with the CUDA backend.
salientgs_add_test(NAME gs_trainer/render_gradient_test SRCS render_gradient_test.cc LINK gs_trainer TIMEOUT 300)
add_library(gs_trainer_test_scene STATIC tiny_scene.cc)
target_link_libraries(gs_trainer_test_scene PUBLIC gs_trainer)
salientgs_add_test(NAME gs_trainer/training_test SRCS training_test.cc LINK gs_trainer_test_scene TIMEOUT 600)
salientgs_add_test(NAME gs_trainer/mcmc_strategy_test SRCS mcmc_strategy_test.cc LINK gs_trainer)
salientgs_add_test(NAME gs_trainer/io_test SRCS io_test.cc LINK gs_trainer)
salientgs_add_test(NAME gs_trainer/synthetic_training_test SRCS synthetic_training_test.cc
  LINK gs_trainer colmap_ext_synthetic TIMEOUT 600)
salientgs_add_test(NAME gs_trainer/scene_test SRCS scene_test.cc LINK gs_trainer)
salientgs_add_test(NAME gs_trainer/importance_scores_test SRCS importance_scores_test.cc LINK gs_trainer)
salientgs_add_test(NAME gs_trainer/importance_sampler_test SRCS importance_sampler_test.cc LINK gs_trainer)
salientgs_add_test(NAME gs_trainer/importance_training_test SRCS importance_training_test.cc LINK gs_trainer_test_scene TIMEOUT 300)
salientgs_add_test(NAME gs_trainer/pose_refinement_test SRCS pose_refinement_test.cc
  LINK gs_trainer colmap_ext_synthetic TIMEOUT 600)
add_subdirectory(fuzz)

# A render file that includes a strategy header is refused, and named.
salientgs_add_layer_refusal_test(gs_trainer/layer_check_refuses_wrong_way_include gs_trainer_render
  layer_fixture/render_includes_strategy.h
  "render_includes_strategy.h: #include \"gs_trainer/strategy/mcmc_strategy.h\" \\(gs_trainer_strategy")
