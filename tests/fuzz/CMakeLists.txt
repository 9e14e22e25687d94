# libFuzzer targets, built with clang, AddressSanitizer and UndefinedBehaviorSanitizer in a
# build of their own:
#   cmake -S . -B build-fuzz -DPATCHWAVE_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz -j2 && ctest --test-dir build-fuzz
# CTest runs each target for a short, fixed number of runs from its committed seed corpus;
# a long run is `build-fuzz/tests/fuzz/fuzz_X -max_total_time=600 SCRATCH tests/fuzz/corpus/fuzz_X`
# (libFuzzer writes new inputs into the first folder: never the committed one).
set(PATCHWAVE_FUZZ_RUNS 3000 CACHE STRING "Runs per fuzz target under CTest")

function(patchwave_fuzzer name source)
  cmake_parse_arguments(ARG "" "" "LIBS;DEFINES" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE patchwave_internal)
  target_compile_definitions(${name} PRIVATE ${ARG_DEFINES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  # libFuzzer adds what it finds to the first corpus folder: a scratch one in the build
  # tree, so the committed seeds stay as they are. Fixed seed and run count: repeatable.
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/found-${name})
  file(MAKE_DIRECTORY ${scratch})
  add_test(NAME ${name} COMMAND ${name} -runs=${PATCHWAVE_FUZZ_RUNS} -seed=1 -max_len=65536
                                        -rss_limit_mb=2048 ${scratch} ${corpus})
endfunction()

patchwave_fuzzer(fuzz_bundle_index bundle_index_fuzzer.cpp LIBS patchwave_codec)
patchwave_fuzzer(fuzz_stream_decoder stream_decoder_fuzzer.cpp LIBS patchwave_core)
target_sources(fuzz_stream_decoder PRIVATE ${CMAKE_SOURCE_DIR}/tests/support/test_meshes.cpp)
foreach(format Ply Obj Off Stl Gltf)
  string(TOLOWER ${format} lower)
  patchwave_fuzzer(fuzz_${lower}_reader mesh_reader_fuzzer.cpp LIBS patchwave_io
                   DEFINES PATCHWAVE_FUZZ_FORMAT=MeshFormat::k${format})
endforeach()
