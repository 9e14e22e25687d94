target_sources(patchwave_core PRIVATE
  context_priors.cpp
  quantize.cpp
  range_encoder.cpp
  range_decoder.cpp
  zerotree_state.cpp
  zerotree_encoder.cpp
  zerotree_decoder.cpp)
if(NOT EMSCRIPTEN)
  target_sources(patchwave_codec PRIVATE draco_base.cpp)
endif()
