target_sources(patchwave_remesh PRIVATE clean.cpp creases.cpp decimate.cpp manifold.cpp parametrization.cpp resample.cpp
                                         unfold.cpp fit.cpp remesh.cpp)
