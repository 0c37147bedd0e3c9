# The viewer's bundle (client/web/dist, not committed): `node scripts/build.mjs` generates the
# primesh.v1 TypeScript code and bundles it with esbuild. Needs node and `npm ci` (scripts/setup).
find_program(PRIMESH_NODE node)
if(NOT PRIMESH_NODE)
  message(STATUS "node not found: the web viewer is not built (scripts/setup installs Node.js)")
  return()
endif()
file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.ts
     ${CMAKE_CURRENT_SOURCE_DIR}/static/*)
file(GLOB viewer_protos ${PROJECT_SOURCE_DIR}/proto/primesh/v1/*.proto)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_SOURCE_DIR}/dist/viewer.js
  COMMAND ${PRIMESH_NODE} scripts/build.mjs
  DEPENDS ${viewer_sources} ${viewer_protos} scripts/build.mjs package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "The web viewer (esbuild)")
add_custom_target(primesh_viewer ALL DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dist/viewer.js)
