target_sources(patchwave_core PRIVATE weights.cpp predict.cpp frame.cpp transform.cpp statistics.cpp)
