patchwave_test(test_patch SOURCES layout_test.cpp transform_test.cpp stitch_test.cpp LIBS patchwave_codec)

# Where patch coding loses against the global chain (not a test):
# ./build/tests/patch/bench_patch_coding MESH.ply [--rule 1|2]
add_executable(bench_patch_coding bench_patch_coding.cpp)
target_link_libraries(bench_patch_coding PRIVATE patchwave_internal patchwave_codec patchwave_io)
target_include_directories(bench_patch_coding PRIVATE ${CMAKE_SOURCE_DIR}/codec)
target_compile_options(bench_patch_coding PRIVATE ${PATCHWAVE_WARNINGS})

# The zerotree coder's context priors from semi-regular meshes (not a test):
# ./build/tests/patch/train_priors SR_MESH.ply ... > codec/coding/context_priors.cpp
add_executable(train_priors train_priors.cpp)
target_link_libraries(train_priors PRIVATE patchwave_internal patchwave_codec patchwave_io)
target_include_directories(train_priors PRIVATE ${CMAKE_SOURCE_DIR}/codec)
target_compile_options(train_priors PRIVATE ${PATCHWAVE_WARNINGS})
