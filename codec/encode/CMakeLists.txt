target_sources(patchwave_codec PRIVATE
  encoder.cpp
  base_coding.cpp
  exact_mesh.cpp
  precision.cpp
  partition.cpp
  stream_coding.cpp
  adaptive_filters.cpp
  calibration.cpp
  rate_control.cpp
  assembly.cpp)
