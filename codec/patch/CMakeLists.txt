target_sources(patchwave_core PRIVATE layout.cpp transform.cpp stitch.cpp)
