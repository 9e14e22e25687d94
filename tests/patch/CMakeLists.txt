patchwave_test(test_patch SOURCES layout_test.cpp transform_test.cpp stitch_test.cpp)
