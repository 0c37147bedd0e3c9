# The gateway's generated code (deploy/gateway/gen, not committed) from proto/primesh/v1 with
# protoc-gen-es. Needs node and `npm ci` (scripts/setup).
find_program(PRIMESH_NODE node)
if(NOT PRIMESH_NODE)
  message(STATUS "node not found: the web gateway is not generated (scripts/setup installs Node.js)")
  return()
endif()
file(GLOB gateway_protos ${PROJECT_SOURCE_DIR}/proto/primesh/v1/*.proto
     ${CMAKE_CURRENT_SOURCE_DIR}/proto/grpc/health/v1/*.proto)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_SOURCE_DIR}/gen/primesh/v1/reconstruction_service_pb.js
  COMMAND ${PRIMESH_NODE} scripts/generate.mjs
  DEPENDS ${gateway_protos} scripts/generate.mjs package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "The web gateway's code from primesh.v1 (protoc-gen-es)")
add_custom_target(primesh_gateway ALL
                  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen/primesh/v1/reconstruction_service_pb.js)
