target_sources(patchwave_remesh PRIVATE clean.cpp decimate.cpp resample.cpp unfold.cpp remesh.cpp)
