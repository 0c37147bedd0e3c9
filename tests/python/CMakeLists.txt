# A foreign client: Debian's python3-grpcio with stubs generated from our proto by protoc and
# grpc_python_plugin, driving primesh-server as a process.
find_program(PRIMESH_GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(NOT PRIMESH_GRPC_PYTHON_PLUGIN)
  message(STATUS "grpc_python_plugin not found: the Python client test is skipped")
  return()
endif()
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen})
set(protos google/rpc/status.proto primesh/v1/resources.proto
           primesh/v1/reconstruction_service.proto)
set(outputs ${gen}/google/rpc/status_pb2.py ${gen}/primesh/v1/resources_pb2.py
            ${gen}/primesh/v1/reconstruction_service_pb2.py
            ${gen}/primesh/v1/reconstruction_service_pb2_grpc.py)
set(proto_paths)
foreach(p ${protos})
  list(APPEND proto_paths ${PROJECT_SOURCE_DIR}/proto/${p})
endforeach()
add_custom_command(
  OUTPUT ${outputs}
  COMMAND ${PRIMESH_PROTOC} -I${PROJECT_SOURCE_DIR}/proto --python_out=${gen} --grpc_out=${gen}
          --plugin=protoc-gen-grpc=${PRIMESH_GRPC_PYTHON_PLUGIN} ${protos}
  DEPENDS ${proto_paths}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/proto
  COMMENT "Python stubs of primesh.v1")
add_custom_target(primesh_python_stubs ALL DEPENDS ${outputs})
add_test(NAME python_service_client
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/service_client_test.py
                 --server $<TARGET_FILE:primesh-server> --stubs ${gen})
set_tests_properties(python_service_client PROPERTIES TIMEOUT 120)
