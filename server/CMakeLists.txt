# primesh::server: the service as a library (the in-process integration tests link it), and the
# primesh-server binary.
# crc32c and sha256, which the client uses too.
add_library(primesh_service_util STATIC crc32c.cc sha256.cc)
add_library(primesh::service_util ALIAS primesh_service_util)
target_include_directories(primesh_service_util PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib/include)
target_link_libraries(primesh_service_util PUBLIC absl::statusor PRIVATE OpenSSL::Crypto absl::strings)

add_library(primesh_server STATIC
  blob_store.h curves.cc file_blob_store.cc job_manager.cc log.cc metrics.cc options.cc
  reconstruction_service.cc server.cc sqlite_job_store.cc status.cc thread_pool.cc)
add_library(primesh::server ALIAS primesh_server)
target_include_directories(primesh_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(primesh_server
  PUBLIC primesh::proto primesh::service_util primesh::pipeline primesh::io absl::status absl::statusor absl::time
  PRIVATE gRPC::grpc++_reflection SQLite::SQLite3 OpenSSL::Crypto prometheus-cpp::pull
          prometheus-cpp::core absl::strings absl::str_format Threads::Threads)

add_executable(primesh-server main.cc)
target_link_libraries(primesh-server PRIVATE primesh::server CLI11::CLI11)
