cmake_minimum_required(VERSION 3.25)
project(primesh VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(PRIMESH_BUILD_TESTS "Build the unit and integration tests" ON)
option(PRIMESH_BUILD_BENCH "Build the benchmarks in bench/" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_compile_options(-Wall -Wextra)

include(cmake/dependencies.cmake)
include(cmake/primesh.cmake)

add_subdirectory(lib)
add_subdirectory(client)
if(PRIMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PRIMESH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
