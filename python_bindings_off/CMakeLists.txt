# Placeholder for optional Python bindings (pycolmap-style module tree mirroring
# colmap_ext/ and gs_trainer/). OFF by default; nothing is built yet.
if(NOT SALIENTGS_PYTHON)
  return()
endif()
message(FATAL_ERROR "SALIENTGS_PYTHON=ON: the Python bindings are not implemented yet")
