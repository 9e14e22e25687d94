target_sources(patchwave_core PRIVATE index.cpp)
