# The public API stands on its own: every header of codec/include/patchwave/ compiles
# alone, with only that folder and Eigen on the include path (no private header of
# codec/ leaks into it). A header that needs an internal one fails the build.
file(GLOB public_headers CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/codec/include/patchwave/*.h)
set(sources)
foreach(header ${public_headers})
  get_filename_component(name ${header} NAME_WE)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/include_${name}.cpp)
  file(WRITE ${source}.in "#include \"patchwave/${name}.h\"  // first: nothing before it\n")
  configure_file(${source}.in ${source} COPYONLY)
  list(APPEND sources ${source})
endforeach()
add_library(public_headers_alone OBJECT ${sources})
target_include_directories(public_headers_alone PRIVATE ${CMAKE_SOURCE_DIR}/codec/include)
target_link_libraries(public_headers_alone PRIVATE Eigen3::Eigen)
target_compile_options(public_headers_alone PRIVATE ${PATCHWAVE_WARNINGS})
