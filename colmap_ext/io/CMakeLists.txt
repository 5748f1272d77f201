# COLMAP 3.8 database, sparse model and camera model I/O (docs/formats.md).
salientgs_add_library(colmap_ext_io
  SRCS camera_models.cc camera.cc reconstruction.cc features.cc
       model_io.cc model_io_binary.cc model_io_text.cc
       database.cc database_schema.cc database_statement.cc database_features.cc
  PUBLIC_LINK colmap_ext_util Eigen3::Eigen SQLite::SQLite3)
# Held to its links: its includes and a program linked with them alone (cmake/SalientgsHelpers.cmake).
salientgs_check_layer(colmap_ext_io .)
