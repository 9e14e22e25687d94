# patchwave_test(test_coding SOURCES ...)
