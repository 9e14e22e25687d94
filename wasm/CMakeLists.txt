# The decoder side of codec/ as an ES module for browsers, Web Workers and Node.
# Output: wasm/dist/patchwave.mjs + patchwave.wasm (ignored by git), loaded by wasm/index.mjs.
add_executable(patchwave_wasm bindings.cpp geometry.cpp)
target_link_libraries(patchwave_wasm PRIVATE patchwave_internal patchwave_core)
set_target_properties(patchwave_wasm PROPERTIES
  OUTPUT_NAME patchwave
  SUFFIX .mjs
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/dist)
# Exceptions stay enabled so that a failed allocation becomes a message instead of an
# abort; Status carries every other failure to JavaScript, where index.mjs turns it into
# an Error.
set(PATCHWAVE_WASM_EH -fwasm-exceptions)
target_compile_options(patchwave_core PRIVATE ${PATCHWAVE_WASM_EH})
target_compile_options(patchwave_wasm PRIVATE ${PATCHWAVE_WASM_EH} ${PATCHWAVE_WARNINGS})
target_link_options(patchwave_wasm PRIVATE
  --bind ${PATCHWAVE_WASM_EH} -O3
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createPatchwaveModule
  -sENVIRONMENT=web,worker -sALLOW_MEMORY_GROWTH=1 -sFILESYSTEM=0)
