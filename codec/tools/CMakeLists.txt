# The command-line tool: main (patchwave.cpp) and one file per subcommand (commands.h).
add_executable(patchwave_cli patchwave.cpp command_util.cpp info_command.cpp metric_command.cpp
                             subdivide_command.cpp convert_command.cpp noise_command.cpp encode_command.cpp
                             remesh_command.cpp segment_command.cpp decode_command.cpp progress_bar.cpp)
set_target_properties(patchwave_cli PROPERTIES OUTPUT_NAME patchwave
                                                RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(patchwave_cli PRIVATE patchwave_internal patchwave_io patchwave_metric patchwave_codec patchwave_remesh CLI11::CLI11
                                            nlohmann_json::nlohmann_json)
target_compile_options(patchwave_cli PRIVATE ${PATCHWAVE_WARNINGS})
