# Integration tests of the service: the server in-process and as a process on 127.0.0.1 port 0.
add_library(primesh_service_env STATIC service_env.cc)
target_include_directories(primesh_service_env PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(primesh_service_env PUBLIC primesh::proto primesh::service_util)

primesh_test(NAME checksum_test SRCS checksum_test.cc DEPS primesh::service_util)
primesh_test(NAME service_test SRCS service_test.cc DEPS primesh::server primesh_service_env)
primesh_test(NAME process_test SRCS process_test.cc DEPS primesh_service_env)
target_compile_definitions(process_test PRIVATE
  PRIMESH_SERVER_BINARY="$<TARGET_FILE:primesh-server>"
  PRIMESH_CLIENT_BINARY="$<TARGET_FILE:primesh>")
add_dependencies(process_test primesh-server primesh)
