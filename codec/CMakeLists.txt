# Libraries, one a concern, so that each builds and tests on its own:
#   patchwave_core      what decoding needs, and nothing else: portable C++17 with Eigen
#                       only, compiled natively and to WebAssembly (core/, mesh basics,
#                       the hierarchy, synthesis, zerotree decoding, the patch layout and
#                       stitching, the bundle index reader and fetch order, decode/).
#   patchwave_codec     the encoder and native decoding: encode/, segment/, analysis,
#                       quantisation and the encoders of coding/, the index writer,
#                       subdivision detection, topology statistics, the Draco base and
#                       decode/'s libdraco entry points. Draco, metric.    native only
#   patchwave_io        mesh files (io/): zlib, tinygltf.                  native only
#   patchwave_metric    surface distance (metric/): BVH, threads.          native only
#   patchwave_remesh    irregular meshes to semi-regular ones (remesh/).    native only
#   patchwave           the command-line tool (tools/).                    native only
# Each concern folder lists its own sources in its CMakeLists.txt, core's and codec's
# files side by side.

# The private headers beside the code, for the project's own tests, tools and the
# WebAssembly bindings (a library user includes only include/patchwave/).
add_library(patchwave_internal INTERFACE)
target_include_directories(patchwave_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

function(patchwave_library name)
  add_library(${name} STATIC)
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${PATCHWAVE_WARNINGS})
endfunction()

patchwave_library(patchwave_core)
target_link_libraries(patchwave_core PUBLIC Eigen3::Eigen)
# Decoded positions must be bit-identical natively and in WebAssembly: no vectorised
# Eigen reductions (their summation order differs between targets), no FMA contraction.
target_compile_definitions(patchwave_core PUBLIC EIGEN_DONT_VECTORIZE)
target_compile_options(patchwave_core PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
if(NOT EMSCRIPTEN)
  patchwave_library(patchwave_codec)
  target_link_libraries(patchwave_codec PUBLIC patchwave_core PRIVATE patchwave_metric draco::draco)
endif()

add_subdirectory(core)
add_subdirectory(mesh)
add_subdirectory(hierarchy)
add_subdirectory(wavelet)
add_subdirectory(coding)
add_subdirectory(patch)
add_subdirectory(bundle)
add_subdirectory(decode)
if(NOT EMSCRIPTEN)
  add_subdirectory(segment)
  add_subdirectory(encode)
endif()

if(NOT EMSCRIPTEN)
  patchwave_library(patchwave_io)
  target_link_libraries(patchwave_io PUBLIC patchwave_core
                        PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF)
  add_subdirectory(io)

  patchwave_library(patchwave_metric)
  target_link_libraries(patchwave_metric PUBLIC patchwave_core PRIVATE Threads::Threads)
  add_subdirectory(metric)

  patchwave_library(patchwave_remesh)
  target_link_libraries(patchwave_remesh PUBLIC patchwave_codec patchwave_metric)
  add_subdirectory(remesh)

  if(NOT PATCHWAVE_FUZZ)
    add_subdirectory(tools)
  endif()
endif()
