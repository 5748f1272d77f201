salientgs_add_library(colmap_ext_controllers
  SRCS colmap_runner.cc option_manager.cc
  PUBLIC_LINK colmap_ext_util)
# Held to its links: its includes and a program linked with them alone (cmake/SalientgsHelpers.cmake).
salientgs_check_layer(colmap_ext_controllers .)
