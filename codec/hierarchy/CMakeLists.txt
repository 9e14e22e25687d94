target_sources(patchwave_core PRIVATE hierarchy.cpp)
if(NOT EMSCRIPTEN)
  target_sources(patchwave_codec PRIVATE detect.cpp)
endif()
