patchwave_test(test_wavelet
  SOURCES
    weights_test.cpp
    predict_test.cpp
    frame_test.cpp
    transform_test.cpp
    statistics_test.cpp
  LIBS patchwave_codec patchwave_io)
