# tests for gs_trainer (CPU; fast). GPU parity tests live with the CUDA backend.
salientgs_add_test(NAME gs_trainer/render_gradient_test SRCS render_gradient_test.cc LINK gs_trainer TIMEOUT 300)
