target_sources(patchwave_core PRIVATE mesh.cpp topology.cpp)
