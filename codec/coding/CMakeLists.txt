target_sources(patchwave_core PRIVATE
  context_priors.cpp
  range_decoder.cpp
  zerotree_state.cpp
  zerotree_decoder.cpp)
if(NOT EMSCRIPTEN)
  target_sources(patchwave_codec PRIVATE
    quantize.cpp
    range_encoder.cpp
    zerotree_encoder.cpp
    draco_base.cpp)
endif()
