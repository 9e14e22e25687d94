patchwave_test(test_decode SOURCES file_decoder_test.cpp LIBS patchwave_codec)

# Native side of the WebAssembly decode benchmark (tests/node/bench_decode.mjs), not a test.
add_executable(bench_decode bench_decode.cpp ${CMAKE_SOURCE_DIR}/wasm/geometry.cpp)
target_include_directories(bench_decode PRIVATE ${CMAKE_SOURCE_DIR}/wasm)
target_link_libraries(bench_decode PRIVATE patchwave_internal patchwave_codec patchwave_io)
target_compile_options(bench_decode PRIVATE ${PATCHWAVE_WARNINGS})
