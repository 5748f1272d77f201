salientgs_add_library(colmap_ext_controllers
  SRCS colmap_runner.cc option_manager.cc
  PUBLIC_LINK colmap_ext_util)
