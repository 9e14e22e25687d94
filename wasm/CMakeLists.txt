# The decoder side of codec/ as an ES module for browsers, Web Workers and Node.
# Output: wasm/dist/patchwave.mjs + patchwave.wasm (ignored by git), loaded by wasm/index.mjs.
add_executable(patchwave_wasm bindings.cpp)
target_link_libraries(patchwave_wasm PRIVATE patchwave_core)
set_target_properties(patchwave_wasm PROPERTIES
  OUTPUT_NAME patchwave
  SUFFIX .mjs
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/dist)
# Exceptions stay enabled so that a C++ failure never aborts the module; Status carries
# messages to JavaScript, where index.mjs turns them into Error objects.
target_compile_options(patchwave_core PRIVATE -fexceptions)
target_compile_options(patchwave_wasm PRIVATE -fexceptions)
target_link_options(patchwave_wasm PRIVATE
  --bind -fexceptions -O3
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createPatchwaveModule
  -sENVIRONMENT=web,worker -sALLOW_MEMORY_GROWTH=1 -sFILESYSTEM=0)
