target_sources(patchwave_io PRIVATE
  read_mesh.cpp
  gzip.cpp
  ply_reader.cpp
  obj_reader.cpp
  off_reader.cpp
  stl_reader.cpp
  gltf_reader.cpp
  write_mesh.cpp
  ply_writer.cpp
  obj_writer.cpp
  glb_writer.cpp
  file.cpp)
