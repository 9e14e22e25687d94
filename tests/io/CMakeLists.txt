patchwave_test(test_io
  SOURCES
    read_mesh_test.cpp
    text_reader_test.cpp
    ply_reader_test.cpp
    ply_writer_test.cpp
    obj_reader_test.cpp
    obj_writer_test.cpp
    off_reader_test.cpp
    stl_reader_test.cpp
    gltf_reader_test.cpp
    glb_writer_test.cpp
    write_mesh_test.cpp
    shared_data_test.cpp
  LIBS patchwave_io ZLIB::ZLIB nlohmann_json::nlohmann_json)
