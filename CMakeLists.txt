cmake_minimum_required(VERSION 3.25)
project(edwards VERSION 0.1.0 LANGUAGES CXX)

# Reproducibility (docs/physics.md, "Determinism"): no -ffast-math, no -march=native.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EDWARDS_WERROR "Treat warnings as errors (scripts/test and CI turn this on)" OFF)
option(EDWARDS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(EDWARDS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(EDWARDS_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# A fuzzing build instruments everything for libFuzzer's coverage and checks it with ASan and
# UBSan; it is a build of its own (e.g. build-fuzz), not the Release build.
if(EDWARDS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EDWARDS_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(edwards_warnings INTERFACE)
target_compile_options(edwards_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast)
if(EDWARDS_WERROR)
  target_compile_options(edwards_warnings INTERFACE -Werror)
endif()

find_package(Eigen3 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Boost REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)

# The version string stored with every run (scene, seed, code version), computed at every build
# by cmake/version.cmake (engine/CMakeLists.txt). A source tree without .git (the container build,
# docker/Dockerfile) passes -DEDWARDS_GIT_DESCRIBE=... instead.
set(EDWARDS_GIT_DESCRIBE "" CACHE STRING "Version suffix; empty: git describe at build time")

include(cmake/layers.cmake)
add_subdirectory(engine)
add_subdirectory(storage)
add_subdirectory(client)
add_subdirectory(proto)
add_subdirectory(server)
if(EDWARDS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EDWARDS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(EDWARDS_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
