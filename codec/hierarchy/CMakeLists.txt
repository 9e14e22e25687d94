target_sources(patchwave_core PRIVATE hierarchy.cpp detect.cpp)
