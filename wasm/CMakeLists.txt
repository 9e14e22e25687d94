# The decoder side of codec/ as a standalone WebAssembly module for browsers, Web Workers
# and Node: wasm/dist/patchwave.wasm (ignored by git), which wasm/index.mjs instantiates
# itself (no Emscripten glue), and dist/index.mjs, the minified copy of index.mjs.
add_executable(patchwave_wasm bindings.cpp geometry.cpp values.h)
target_link_libraries(patchwave_wasm PRIVATE patchwave_internal patchwave_core)
set_target_properties(patchwave_wasm PROPERTIES
  OUTPUT_NAME patchwave
  SUFFIX .wasm
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/dist)
# Status carries every failure to JavaScript, where index.mjs turns it into an Error; a
# failed allocation leaves by a JavaScript error from the new handler (bindings.cpp), so
# C++ exceptions are off (they took a third of the code). Nothing asks a type at run time.
set(PATCHWAVE_WASM_EH -fno-exceptions -fno-rtti)
# Link-time optimisation: the linker optimises the decoder as one program (inlining across
# sources, dropping what no export reaches); each function keeps its source's -O3 or -Oz.
set(PATCHWAVE_WASM_LTO -flto)
# Bulk memory (memory.copy, memory.fill; every browser since 2021, Node 12.5+): copies and
# fills become instructions instead of libc's memcpy, memmove and memset (479 B gzip).
set(PATCHWAVE_WASM_FEATURES -mbulk-memory)
target_compile_options(patchwave_core PRIVATE ${PATCHWAVE_WASM_EH} ${PATCHWAVE_WASM_LTO} ${PATCHWAVE_WASM_FEATURES})
# Code that runs once a bundle (reading the index, the patch layout, the bindings) is
# compiled for size; the decoding loops keep -O3 (at -Os Eigen is not inlined and decoding
# is 15x slower). Not a cache variable, so that a change here reaches existing builds.
set(PATCHWAVE_WASM_SIZE_SOURCES core/message.cpp core/sort.cpp bundle/index_reader.cpp bundle/index_codes.cpp
    bundle/fetch_order.cpp decode/bundle_decoder.cpp decode/file_decoder.cpp hierarchy/base_level.cpp patch/layout.cpp)
set(PATCHWAVE_WASM_SIZE_OPT -Oz CACHE STRING "optimisation of the size sources")
list(TRANSFORM PATCHWAVE_WASM_SIZE_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/codec/)
set_source_files_properties(${PATCHWAVE_WASM_SIZE_SOURCES} TARGET_DIRECTORY patchwave_core
                            PROPERTIES COMPILE_OPTIONS ${PATCHWAVE_WASM_SIZE_OPT})
set_source_files_properties(bindings.cpp PROPERTIES COMPILE_OPTIONS ${PATCHWAVE_WASM_SIZE_OPT})
target_compile_options(patchwave_wasm PRIVATE ${PATCHWAVE_WASM_EH} ${PATCHWAVE_WASM_LTO} ${PATCHWAVE_WASM_FEATURES} ${PATCHWAVE_WARNINGS})
target_link_options(patchwave_wasm PRIVATE
  ${PATCHWAVE_WASM_EH} ${PATCHWAVE_WASM_LTO} ${PATCHWAVE_WASM_FEATURES} -O3 -sMALLOC=emmalloc -sALLOW_MEMORY_GROWTH=1
  # No main, no JavaScript runtime: the exports (pw_*, EMSCRIPTEN_KEEPALIVE) and three
  # imports that index.mjs gives (bindings.cpp's out-of-memory exit, the note that memory
  # grew, exit). Emscripten's glue was 16 KB that the exports did not need.
  --no-entry -sSTANDALONE_WASM
  # Binaryen's -O3 run again until the module stops shrinking.
  -sBINARYEN_EXTRA_PASSES=--converge)
# dist/index.mjs, what pages load: index.mjs minified (build-dist.mjs, esbuild from
# npm ci); index.mjs stays the readable source.
find_program(PATCHWAVE_NODE node REQUIRED)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_SOURCE_DIR}/dist/index.mjs
  COMMAND ${PATCHWAVE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build-dist.mjs
  DEPENDS patchwave_wasm ${CMAKE_CURRENT_SOURCE_DIR}/index.mjs ${CMAKE_CURRENT_SOURCE_DIR}/build-dist.mjs
  COMMENT "Minifying wasm/index.mjs into wasm/dist/index.mjs"
  VERBATIM)
add_custom_target(patchwave_wasm_dist ALL DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dist/index.mjs)
