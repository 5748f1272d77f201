# The bottom of the house: salientgs::Error, the THROW_* / CHECK_OPTION* macros and logging.
# Everything links it; cuda/ links nothing else of ours.
salientgs_add_library(salientgs_base
  SRCS logging.cc
  PUBLIC_LINK glog::glog)
salientgs_add_library(colmap_ext_util
  SRCS bitmap.cc file.cc json.cc progress.cc string.cc subprocess.cc
  HEADERS enum_names.h omp_threads.h timer.h
  PUBLIC_LINK salientgs_base Threads::Threads OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json
  PRIVATE_LINK salientgs_stb)
salientgs_require_claimed_headers(.)
salientgs_check_layer(salientgs_base)
salientgs_check_layer(colmap_ext_util)
