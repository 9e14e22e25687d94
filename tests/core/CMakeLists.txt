patchwave_test(test_core SOURCES crc32_test.cpp byte_io_test.cpp message_test.cpp sort_test.cpp trig_test.cpp)
