patchwave_test(test_mesh SOURCES mesh_test.cpp topology_test.cpp LIBS patchwave_codec)
