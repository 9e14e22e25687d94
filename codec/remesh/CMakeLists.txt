target_sources(patchwave_remesh PRIVATE clean.cpp creases.cpp decimate.cpp resample.cpp unfold.cpp remesh.cpp)
