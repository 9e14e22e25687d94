target_sources(patchwave_core PRIVATE base_level.cpp hierarchy.cpp)
if(NOT EMSCRIPTEN)
  target_sources(patchwave_codec PRIVATE detect.cpp)
endif()
