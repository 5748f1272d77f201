salientgs_add_library(colmap_ext_util
  SRCS bitmap.cc file.cc json.cc logging.cc progress.cc string.cc subprocess.cc
  PUBLIC_LINK glog::glog Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE_LINK salientgs_stb)
