target_sources(patchwave_remesh PRIVATE clean.cpp manifold.cpp decimate.cpp resample.cpp unfold.cpp remesh.cpp)
