# salientgs_add_library(NAME SRCS ... [HEADERS ...] [PUBLIC_LINK ...] [PRIVATE_LINK ...])
#   One static library per source folder; include paths are from the repo root.
#   The library owns the header beside each source (foo.cc -> foo.h) and the HEADERS
#   named (header-only parts, or headers kept in another folder, as cuda/include's),
#   for the include half of salientgs_check_layer.
function(salientgs_add_library name)
  cmake_parse_arguments(ARG "" "" "SRCS;HEADERS;PUBLIC_LINK;PRIVATE_LINK" ${ARGN})
  add_library(${name} STATIC ${ARG_SRCS})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LINK} PRIVATE ${ARG_PRIVATE_LINK})
  target_compile_options(${name} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unused-parameter>)
  set(owned ${ARG_HEADERS})
  foreach(src IN LISTS ARG_SRCS)
    string(REGEX REPLACE "\\.(cc|cu)$" ".h" header ${src})
    if(NOT header STREQUAL src AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${header})
      list(APPEND owned ${header})
    endif()
  endforeach()
  salientgs_own_headers(${name} ${owned})
endfunction()

# salientgs_own_headers(TARGET HEADER...): records TARGET as the owner of each HEADER
# (relative to the current source folder) in the header map that the include checks
# read (salientgs_header_owners.cmake in the build folder, written once all targets are
# known). A header the map does not name falls back to its folder's rule
# (SalientgsCheckIncludes.cmake).
function(salientgs_own_headers target)
  foreach(header IN LISTS ARGN)
    get_filename_component(path ${header} ABSOLUTE)
    if(NOT EXISTS ${path})
      message(FATAL_ERROR "salientgs_own_headers(${target}): no header ${path}")
    endif()
    file(RELATIVE_PATH path ${CMAKE_SOURCE_DIR} ${path})
    get_property(owners GLOBAL PROPERTY SALIENTGS_HEADER_OWNERS)
    foreach(entry IN LISTS owners)
      if(entry MATCHES "^([^=]+)=(.+)$" AND CMAKE_MATCH_1 STREQUAL path)
        message(FATAL_ERROR "salientgs_own_headers(${target}): ${path} is already ${CMAKE_MATCH_2}'s")
      endif()
    endforeach()
    set_property(GLOBAL APPEND PROPERTY SALIENTGS_HEADER_OWNERS "${path}=${target}")
  endforeach()
endfunction()

# salientgs_require_claimed_headers(FOLDER): in a folder of several libraries the folder's
# name says nothing of whose a header is, so each header directly under FOLDER must be
# claimed by one library (beside its source, or in HEADERS); checked once every target is
# known, failing the configuration with the headers nobody claimed.
function(salientgs_require_claimed_headers folder)
  get_filename_component(folder ${folder} ABSOLUTE)
  set_property(GLOBAL APPEND PROPERTY SALIENTGS_CLAIMED_FOLDERS ${folder})
endfunction()

set(SALIENTGS_HEADER_OWNERS_FILE ${CMAKE_BINARY_DIR}/salientgs_header_owners.cmake)
function(_salientgs_write_header_owners)
  get_property(entries GLOBAL PROPERTY SALIENTGS_HEADER_OWNERS)
  set(content "")
  set(claimed "")
  foreach(entry IN LISTS entries)
    string(REGEX MATCH "^([^=]+)=(.+)$" _ ${entry})
    string(APPEND content "set(\"OWNER_${CMAKE_MATCH_1}\" ${CMAKE_MATCH_2})\n")
    list(APPEND claimed ${CMAKE_MATCH_1})
  endforeach()
  get_property(folders GLOBAL PROPERTY SALIENTGS_CLAIMED_FOLDERS)
  set(unclaimed "")
  foreach(folder IN LISTS folders)
    file(GLOB headers RELATIVE ${CMAKE_SOURCE_DIR} CONFIGURE_DEPENDS ${folder}/*.h ${folder}/*.cuh)
    foreach(header IN LISTS headers)
      if(NOT header IN_LIST claimed)
        string(APPEND unclaimed "\n  ${header}")
      endif()
    endforeach()
  endforeach()
  if(unclaimed)
    message(FATAL_ERROR "No library claims these headers (a folder of several libraries needs each "
                        "header beside a library's source or in its HEADERS):${unclaimed}")
  endif()
  file(CONFIGURE OUTPUT ${SALIENTGS_HEADER_OWNERS_FILE} CONTENT "${content}" @ONLY)
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _salientgs_write_header_owners)

# salientgs_add_test(NAME module/name SRCS ... LINK ... [LABELS ...] [TIMEOUT s])
#   A GoogleTest executable registered with CTest as module/name.
function(salientgs_add_test)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "SRCS;LINK;LABELS" ${ARGN})
  string(REPLACE "/" "_" target "test_${ARG_NAME}")
  add_executable(${target} ${ARG_SRCS})
  target_link_libraries(${target} PRIVATE ${ARG_LINK} salientgs_testing GTest::gtest OpenMP::OpenMP_CXX)
  if(SALIENTGS_TEST_PCH)
    target_precompile_headers(${target} REUSE_FROM salientgs_test_pch)
    target_compile_options(${target} PRIVATE -Winvalid-pch)
  endif()
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${ARG_NAME} COMMAND ${target})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "SALIENTGS_SOURCE_DIR=${CMAKE_SOURCE_DIR};SALIENTGS_BINARY_DIR=${CMAKE_BINARY_DIR};QT_QPA_PLATFORM=offscreen")
  if(ARG_LABELS)
    set_tests_properties(${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# salientgs_add_fuzzer(NAME SRCS ... LINK ...): libFuzzer target, only with clang and SALIENTGS_FUZZ.
function(salientgs_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SRCS;LINK" ${ARGN})
  if(NOT SALIENTGS_FUZZ)
    return()
  endif()
  add_executable(${name} ${ARG_SRCS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARG_LINK})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

# salientgs_link_closure(TARGET OUT): TARGET and every library it may use: what it
# links (public and private), followed through the public links of those. A
# dependency's private links ($<LINK_ONLY:...>) are not followed: they are its own
# business, not its dependents'.
function(salientgs_link_closure target out)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(todo ${target} INTERFACE_LINK_LIBRARIES)
  else()
    get_target_property(todo ${target} LINK_LIBRARIES)
  endif()
  if(NOT todo)
    set(todo "")
  endif()
  set(seen ${target})
  list(LENGTH todo left)
  while(left GREATER 0)
    list(POP_FRONT todo item)
    list(LENGTH todo left)
    if(item MATCHES "^\\$<" OR NOT TARGET "${item}" OR item IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${item})
    get_target_property(more ${item} INTERFACE_LINK_LIBRARIES)
    if(more)
      list(APPEND todo ${more})
      list(LENGTH todo left)
    endif()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

# salientgs_check_layer(TARGET [FOLDER]): holds the library TARGET to the libraries it
# links (call it once TARGET's headers are claimed, i.e. after its salientgs_add_library;
# its links are read when the configuration ends):
#  - includes: building TARGET first checks that none of its files includes a header of
#    ours whose library TARGET does not link (SalientgsCheckIncludes.cmake). Its files
#    are its sources, the headers it owns and, with FOLDER (a folder that is one library),
#    everything under FOLDER;
#  - links: TARGET_link_check, an empty program linked with TARGET's whole archive and
#    TARGET's own links only, fails to link when TARGET calls into a library it does not
#    link (a static library alone never fails for that: the final program would hide it).
set(SALIENTGS_CHECK_INCLUDES_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/SalientgsCheckIncludes.cmake)
set(SALIENTGS_LAYER_LINK_CHECK_MAIN ${CMAKE_CURRENT_LIST_DIR}/layer_link_check.cc)
function(salientgs_check_layer target)
  set(files "")
  if(ARGC GREATER 1)
    get_filename_component(folder ${ARGV1} ABSOLUTE)
    file(GLOB_RECURSE files CONFIGURE_DEPENDS ${folder}/*.h ${folder}/*.cc ${folder}/*.cuh ${folder}/*.cu)
  endif()
  get_target_property(type ${target} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(sources ${target} SOURCES)
    get_target_property(source_dir ${target} SOURCE_DIR)
    foreach(src IN LISTS sources)
      get_filename_component(src ${src} ABSOLUTE BASE_DIR ${source_dir})
      list(APPEND files ${src})
    endforeach()
  endif()
  get_property(entries GLOBAL PROPERTY SALIENTGS_HEADER_OWNERS)
  foreach(entry IN LISTS entries)
    if(entry MATCHES "^([^=]+)=${target}$")
      list(APPEND files ${CMAKE_SOURCE_DIR}/${CMAKE_MATCH_1})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES files)
  set(rules ${CMAKE_CURRENT_BINARY_DIR}/${target}_layer_rules.cmake)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/${target}_layer_includes.stamp)
  # The rules are written once every target is defined (_salientgs_write_layer_rules): a
  # library may link one that a later folder defines (cuda/ links salientgs_base).
  set_property(GLOBAL APPEND PROPERTY SALIENTGS_LAYERS ${target})
  set_target_properties(${target} PROPERTIES SALIENTGS_LAYER_RULES ${rules} SALIENTGS_LAYER_FILES "${files}")
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DRULES=${rules} -DSTAMP=${stamp} -P ${SALIENTGS_CHECK_INCLUDES_SCRIPT}
    DEPENDS ${files} ${rules} ${SALIENTGS_HEADER_OWNERS_FILE} ${SALIENTGS_CHECK_INCLUDES_SCRIPT}
    COMMENT "Layer ${target}: includes only what it links"
    VERBATIM)
  add_custom_target(${target}_layer_includes ALL DEPENDS ${stamp})
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()  # headers only: nothing to link
  endif()
  add_dependencies(${target} ${target}_layer_includes)
  add_executable(${target}_link_check ${SALIENTGS_LAYER_LINK_CHECK_MAIN})
  target_link_libraries(${target}_link_check PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${target}>")
  set_target_properties(${target}_link_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/layer_check)
endfunction()

function(_salientgs_write_layer_rules)
  get_property(layers GLOBAL PROPERTY SALIENTGS_LAYERS)
  foreach(target IN LISTS layers)
    salientgs_link_closure(${target} allowed)
    get_target_property(rules ${target} SALIENTGS_LAYER_RULES)
    get_target_property(files ${target} SALIENTGS_LAYER_FILES)
    file(CONFIGURE OUTPUT ${rules} CONTENT
      "set(LAYER ${target})\nset(ALLOWED \"${allowed}\")\nset(FILES \"${files}\")\ninclude(${SALIENTGS_HEADER_OWNERS_FILE})\n" @ONLY)
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _salientgs_write_layer_rules)
