target_sources(patchwave_core PRIVATE bundle_decoder.cpp file_decoder.cpp)
if(NOT EMSCRIPTEN)
  target_sources(patchwave_codec PRIVATE native_file_decoder.cpp)
endif()
