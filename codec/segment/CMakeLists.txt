target_sources(patchwave_codec PRIVATE normalize.cpp aggregate.cpp kmeans.cpp region_growing.cpp project.cpp
                                       patches.cpp segment.cpp)
