# Every dependency comes from Debian 12 packages (scripts/install_deps.sh).
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(glog REQUIRED)
find_package(Ceres REQUIRED)
find_package(faiss REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options graph)
find_package(SQLite3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# VLFeat (libvlfeat-dev) ships no CMake config.
find_path(VLFEAT_INCLUDE_DIR vl/gmm.h REQUIRED)
find_library(VLFEAT_LIBRARY NAMES vl REQUIRED)
add_library(salientgs_vlfeat INTERFACE)
target_include_directories(salientgs_vlfeat SYSTEM INTERFACE ${VLFEAT_INCLUDE_DIR})
target_link_libraries(salientgs_vlfeat INTERFACE ${VLFEAT_LIBRARY})

# stb (libstb-dev): headers plus a static library holding the implementations.
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIBRARY NAMES libstb.a stb REQUIRED)
add_library(salientgs_stb INTERFACE)
target_include_directories(salientgs_stb SYSTEM INTERFACE ${STB_INCLUDE_DIR})
target_link_libraries(salientgs_stb INTERFACE ${STB_LIBRARY})

if(SALIENTGS_TESTS)
  find_package(GTest REQUIRED)
endif()
