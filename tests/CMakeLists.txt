# Catch2 unit tests: one test file per source file, one executable per codec/ folder
# (test_mesh, test_io, ...), so that each concern builds and runs on its own.
# Tests that need ../shared/data are tagged [shared]: registered only when it exists.
# Tests tagged [benchmark] are never registered; the benchmark tools run them.
include(Catch)

# Catch2's main is slow to compile: build it once.
add_library(patchwave_test_support STATIC support/catch_main.cpp support/test_meshes.cpp)
target_include_directories(patchwave_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(patchwave_test_support PUBLIC patchwave_core patchwave_internal Catch2::Catch2)
target_compile_definitions(patchwave_test_support PUBLIC
  PATCHWAVE_SHARED_DATA="${PATCHWAVE_SHARED_DATA}")

set(PATCHWAVE_HAVE_SHARED_DATA OFF)
if(EXISTS "${PATCHWAVE_SHARED_DATA}/README.md")
  set(PATCHWAVE_HAVE_SHARED_DATA ON)
endif()

# patchwave_test(NAME SOURCES... LIBS ...): a test executable and its CTest entries.
function(patchwave_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE patchwave_test_support ${ARG_LIBS})
  target_compile_options(${name} PRIVATE ${PATCHWAVE_WARNINGS})
  catch_discover_tests(${name} TEST_SPEC "~[shared]~[benchmark]")
  if(PATCHWAVE_HAVE_SHARED_DATA)
    catch_discover_tests(${name} TEST_SPEC "[shared]" TEST_PREFIX "shared: ")
  endif()
endfunction()

add_subdirectory(api)
add_subdirectory(core)
add_subdirectory(mesh)
add_subdirectory(io)
add_subdirectory(hierarchy)
add_subdirectory(metric)
add_subdirectory(wavelet)
add_subdirectory(coding)
add_subdirectory(patch)
add_subdirectory(bundle)
add_subdirectory(encode)
add_subdirectory(decode)
add_subdirectory(segment)
add_subdirectory(remesh)
