# The splat viewer of report.html: viewer.js bundled with three.js and Spark into
# one classic script (file:// pages may not import modules), placed where the
# front-end looks for it: <prefix>/share/salientgs/report_viewer.js beside bin/.
# The packages come from `npm ci` in this folder (scripts/install_deps.sh; pinned,
# integrity-checked by package-lock.json); nothing built is committed.
set(SALIENTGS_VIEWER_MODULES ${CMAKE_CURRENT_SOURCE_DIR}/node_modules CACHE INTERNAL "")
set(viewer_js ${CMAKE_BINARY_DIR}/share/salientgs/report_viewer.js)
find_program(SALIENTGS_NODE node)
if(SALIENTGS_NODE AND EXISTS ${SALIENTGS_VIEWER_MODULES}/esbuild/package.json
   AND EXISTS ${SALIENTGS_VIEWER_MODULES}/@sparkjsdev/spark/package.json)
  # A fresh `npm ci` rewrites node_modules/.package-lock.json: bundle again then.
  set(viewer_deps bundle.js viewer.js package-lock.json)
  if(EXISTS ${SALIENTGS_VIEWER_MODULES}/.package-lock.json)
    list(APPEND viewer_deps ${SALIENTGS_VIEWER_MODULES}/.package-lock.json)
  endif()
  add_custom_command(OUTPUT ${viewer_js}
    COMMAND ${SALIENTGS_NODE} bundle.js ${viewer_js}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    DEPENDS ${viewer_deps}
    COMMENT "Bundling report.html's splat viewer")
  add_custom_target(report_viewer_js ALL DEPENDS ${viewer_js})
  install(FILES ${viewer_js} DESTINATION share/salientgs)
  message(STATUS "SalientGS: report viewer: bundled from ${SALIENTGS_VIEWER_MODULES}")
else()
  message(WARNING "SalientGS: report viewer: not built (no node, or no npm packages in "
                  "${SALIENTGS_VIEWER_MODULES}: run scripts/install_deps.sh)")
endif()
