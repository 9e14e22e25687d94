patchwave_test(test_metric
  SOURCES closest_point_test.cpp bvh_test.cpp surface_distance_test.cpp
  LIBS patchwave_metric)

# The benchmark: a plain program (no Catch2), meshes generated or read from the shared data.
add_executable(bench_metric bench_metric.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../support/test_meshes.cpp)
target_include_directories(bench_metric PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(bench_metric PRIVATE patchwave_internal patchwave_codec patchwave_metric)
target_compile_options(bench_metric PRIVATE ${PATCHWAVE_WARNINGS})
target_compile_definitions(bench_metric PRIVATE
  PATCHWAVE_SHARED_DATA="${PATCHWAVE_SHARED_DATA}" PATCHWAVE_BUILD_DIR="${CMAKE_BINARY_DIR}")
