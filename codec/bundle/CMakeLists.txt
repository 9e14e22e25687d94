target_sources(patchwave_core PRIVATE index.cpp bundle_decoder.cpp)
if(NOT EMSCRIPTEN)
  target_sources(patchwave_codec PRIVATE bundle_encoder.cpp)
endif()
