target_sources(patchwave_core PRIVATE mesh.cpp)
if(NOT EMSCRIPTEN)
  target_sources(patchwave_codec PRIVATE topology.cpp)
endif()
