target_sources(patchwave_core PRIVATE normalize.cpp aggregate.cpp kmeans.cpp region_growing.cpp project.cpp
                                      patches.cpp segment.cpp)
