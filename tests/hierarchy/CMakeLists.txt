patchwave_test(test_hierarchy SOURCES hierarchy_test.cpp detect_test.cpp LIBS patchwave_codec patchwave_io)
