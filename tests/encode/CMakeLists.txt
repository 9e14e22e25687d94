# The encoder end to end: its stages through encodeBundle, checked by decoding.
patchwave_test(test_encode SOURCES creases_test.cpp encoder_test.cpp exact_tail_test.cpp patch_coding_test.cpp
  precision_test.cpp
  LIBS patchwave_remesh patchwave_codec patchwave_metric draco::draco)
