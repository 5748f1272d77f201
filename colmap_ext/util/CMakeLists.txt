salientgs_add_library(colmap_ext_util
  SRCS bitmap.cc file.cc logging.cc progress.cc string.cc subprocess.cc
  PUBLIC_LINK glog::glog Threads::Threads
  PRIVATE_LINK salientgs_stb)
