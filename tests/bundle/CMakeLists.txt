patchwave_test(test_bundle SOURCES index_test.cpp LIBS patchwave_codec)
