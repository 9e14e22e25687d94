patchwave_test(test_coding SOURCES
  coding_test_data.cpp
  quantize_test.cpp
  range_coder_test.cpp
  zerotree_test.cpp LIBS patchwave_codec)

# Speed and compression figures (not a test): ./build/tests/coding/bench_coding [--speed|--sizes|--rd]
add_executable(bench_coding bench_coding.cpp coding_test_data.cpp)
target_link_libraries(bench_coding PRIVATE patchwave_internal patchwave_codec patchwave_metric)
target_include_directories(bench_coding PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(bench_coding PRIVATE PATCHWAVE_SHARED_DATA="${PATCHWAVE_SHARED_DATA}")

patchwave_test(test_draco_base SOURCES draco_base_test.cpp LIBS patchwave_codec)

# The exact tail's Draco settings (not a test): ./build/tests/coding/bench_exact_tail MESH... [--bits 12,14,16]
add_executable(bench_exact_tail bench_exact_tail.cpp)
target_link_libraries(bench_exact_tail PRIVATE patchwave_internal patchwave_codec patchwave_metric patchwave_io)
target_compile_options(bench_exact_tail PRIVATE ${PATCHWAVE_WARNINGS})
