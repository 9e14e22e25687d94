patchwave_test(test_remesh
  SOURCES clean_test.cpp decimate_test.cpp parametrization_test.cpp resample_test.cpp unfold_test.cpp remesh_test.cpp
          repair_test.cpp fit_test.cpp
  LIBS patchwave_remesh patchwave_io)

# The benchmark: a plain program over ../shared/data, not run in CI.
add_executable(bench_remesh bench_remesh.cpp)
target_link_libraries(bench_remesh PRIVATE patchwave_internal patchwave_remesh patchwave_io)
target_include_directories(bench_remesh PRIVATE ${CMAKE_SOURCE_DIR}/codec)
target_compile_options(bench_remesh PRIVATE ${PATCHWAVE_WARNINGS})
target_compile_definitions(bench_remesh PRIVATE PATCHWAVE_SHARED_DATA="${PATCHWAVE_SHARED_DATA}")
