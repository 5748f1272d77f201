# COLMAP-facing code. Layers (a folder may use the ones before it):
#   util -> io -> controllers -> synthetic, matching -> retrieval, global_sfm -> exe
# (exe is added from the top level, after gs_trainer; docs/design/architecture.md.)
add_subdirectory(util)
add_subdirectory(io)
add_subdirectory(controllers)
add_subdirectory(synthetic)
add_subdirectory(matching)
add_subdirectory(retrieval)
add_subdirectory(global_sfm)

