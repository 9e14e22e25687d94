target_sources(patchwave_remesh PRIVATE clean.cpp decimate.cpp resample.cpp remesh.cpp)
