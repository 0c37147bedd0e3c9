# primesh_library(NAME name SRCS ... DEPS ...): one module of lib/, a static library whose
# public headers live in lib/include/primesh/<module>/.
function(primesh_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_library(primesh_${ARG_NAME} STATIC ${ARG_SRCS})
  add_library(primesh::${ARG_NAME} ALIAS primesh_${ARG_NAME})
  target_include_directories(primesh_${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/lib/include)
  target_link_libraries(primesh_${ARG_NAME} PUBLIC ${ARG_DEPS})
endfunction()

# primesh_test(NAME name SRCS ... DEPS ...): one GoogleTest binary, registered with ctest.
function(primesh_test)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gmock GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
