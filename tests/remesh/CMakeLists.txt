patchwave_test(test_remesh
  SOURCES clean_test.cpp decimate_test.cpp resample_test.cpp remesh_test.cpp
  LIBS patchwave_remesh patchwave_io)
