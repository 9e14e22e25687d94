# patchwave_test(test_wavelet SOURCES ...)
