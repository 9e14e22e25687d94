target_sources(patchwave_core PRIVATE weights.cpp predict.cpp frame.cpp synthesis.cpp)
if(NOT EMSCRIPTEN)
  target_sources(patchwave_codec PRIVATE analysis.cpp statistics.cpp)
endif()
