# cmake -DRULES=<file> [-DSTAMP=<file>] -P SalientgsCheckIncludes.cmake
#
# The include half of a layer check (salientgs_check_layer in SalientgsHelpers.cmake).
# RULES sets LAYER (a library), ALLOWED (the libraries it may use: itself and what it
# links, followed through their public links) and FILES (its sources, the headers it
# owns and, for a folder that is one library, everything under the folder). Each `#include "..."` of our own code is mapped to the library that
# owns the header; one that LAYER does not link fails the check, naming the file.
# STAMP is touched when every file passes.
cmake_minimum_required(VERSION 3.25)
if(NOT RULES)
  message(FATAL_ERROR "SalientgsCheckIncludes.cmake: -DRULES=<file> is required")
endif()
include(${RULES})

# The library that owns a header, by its path from the repository root: the one the
# header map names (salientgs_own_headers), else its folder's library; empty for
# headers that are not ours (system and third-party headers use <...> anyway). In the
# folders of several libraries every header must be claimed (salientgs_require_claimed_headers
# stops the configuration otherwise), so the folder rule serves folders of one library.
function(_salientgs_header_owner header out)
  set(owner "")
  if(DEFINED "OWNER_${header}")
    set(owner ${OWNER_${header}})
  elseif(header MATCHES "^gs_trainer/([a-z_]+)/")
    set(owner gs_trainer_${CMAKE_MATCH_1})
  elseif(header MATCHES "^colmap_ext/([a-z_]+)/")
    set(owner colmap_ext_${CMAKE_MATCH_1})
  elseif(header MATCHES "^cuda/(raster|loss|optim|mcmc|sfm)/")
    set(owner gs_cuda_${CMAKE_MATCH_1})
  elseif(header MATCHES "^cuda/")
    # cuda/common, and the cuda/include headers of kernel families this build leaves out
    # (no nvcc): only their callers' sources, which such a build skips, include them.
    set(owner gs_cuda_common)
  elseif(header MATCHES "^(tests|python_bindings_off)/")
    set(owner salientgs_${CMAKE_MATCH_1})
  endif()
  set(${out} "${owner}" PARENT_SCOPE)
endfunction()

set(errors "")
foreach(file IN LISTS FILES)
  file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line IN LISTS lines)
    if(NOT line MATCHES "#[ \t]*include[ \t]*\"([^\"]+)\"")
      continue()
    endif()
    set(header ${CMAKE_MATCH_1})
    _salientgs_header_owner(${header} owner)
    if(owner AND NOT owner IN_LIST ALLOWED)
      string(APPEND errors "\n  ${file}: #include \"${header}\" (${owner}, which ${LAYER} does not link)")
    endif()
  endforeach()
endforeach()
if(errors)
  message(FATAL_ERROR "Layer ${LAYER} may include only headers of the libraries it links; found:${errors}\n"
                      "Move what is needed down to a layer ${LAYER} links, or link it if the order allows "
                      "(docs/design/architecture.md).")
endif()
if(STAMP)
  file(TOUCH ${STAMP})
endif()
