# Patchwave: one project, two targets.
#   native:      cmake -S . -B build && cmake --build build -j2 && ctest --test-dir build
#   WebAssembly: emcmake cmake -S . -B build-wasm && cmake --build build-wasm -j2
# The WebAssembly build compiles only the decoder side of codec/ (patchwave_core).
cmake_minimum_required(VERSION 3.20)
project(patchwave VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Warnings for the project's own targets (codec, tools, tests); not for dependencies.
set(PATCHWAVE_WARNINGS $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wshadow -Wno-sign-compare>)
# The test command builds with warnings as errors, so the tree stays warning-free.
option(PATCHWAVE_WERROR "Treat warnings in the project's own targets as errors" OFF)
if(PATCHWAVE_WERROR)
  list(APPEND PATCHWAVE_WARNINGS $<$<CXX_COMPILER_ID:GNU,Clang>:-Werror>)
endif()

# GCC 12's SLP vectoriser drops in-place float rounding (p[0] = double(float(p[0])) for two
# neighbouring elements compiles to nothing at -O2), which would break the float
# round-trips the codec relies on. Off for the whole project.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-tree-slp-vectorize)
endif()

# Meshes in ../shared/data feed the extended tests and benchmarks when they are there.
set(PATCHWAVE_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the shared test meshes (optional)")

option(PATCHWAVE_FUZZ "Build only the libFuzzer targets (clang), with ASan and UBSan" OFF)
if(PATCHWAVE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PATCHWAVE_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fsanitize=fuzzer-no-link -g -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

if(EMSCRIPTEN)
  # The toolchain searches only the wasm sysroot; Eigen is header-only, so take the host's.
  find_package(Eigen3 3.4 REQUIRED CONFIG NO_CMAKE_FIND_ROOT_PATH)
  add_subdirectory(codec)
  add_subdirectory(wasm)
else()
  find_package(Eigen3 3.4 REQUIRED CONFIG)
  find_package(ZLIB REQUIRED)
  find_package(CLI11 2 REQUIRED CONFIG)
  find_package(nlohmann_json 3 REQUIRED CONFIG)
  find_package(TinyGLTF REQUIRED CONFIG)
  find_package(Threads REQUIRED)
  find_package(Catch2 2 REQUIRED)
  find_package(draco 1.5 REQUIRED CONFIG)
  add_subdirectory(codec)
  enable_testing()
  if(PATCHWAVE_FUZZ)
    add_subdirectory(tests/fuzz)
  else()
    add_subdirectory(tests)
  endif()
endif()
