target_sources(patchwave_core PRIVATE index_codes.cpp index_reader.cpp fetch_order.cpp)
if(NOT EMSCRIPTEN)
  target_sources(patchwave_codec PRIVATE index_writer.cpp)
endif()
