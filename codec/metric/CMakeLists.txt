target_sources(patchwave_metric PRIVATE bvh.cpp closest_point.cpp surface_distance.cpp)
