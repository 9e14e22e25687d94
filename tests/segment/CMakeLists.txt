patchwave_test(test_segment
  SOURCES
    normalize_test.cpp
    aggregate_test.cpp
    kmeans_test.cpp
    region_growing_test.cpp
    project_test.cpp
    patches_test.cpp
    segment_test.cpp
  LIBS patchwave_codec patchwave_io)
