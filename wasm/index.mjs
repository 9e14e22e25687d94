// Patchwave decoder for JavaScript: loads the WebAssembly module and wraps its classes so
// that failures surface as Error objects with the decoder's message.
//
//   import { loadPatchwave } from 'patchwave-wasm';
//   const pw = await loadPatchwave();              // Node: reads the .wasm beside this file
//   const h = pw.buildHierarchy(12, faces, 3);     // throws on an invalid base
//   h.faceCount(3); h.faces(3); h.dispose();
import createPatchwaveModule from './dist/patchwave.mjs';

const wasmUrl = new URL('./dist/patchwave.wasm', import.meta.url);

async function wasmBytes() {
  if (typeof process !== 'undefined' && process.versions?.node) {
    const { readFile } = await import('node:fs/promises');
    return readFile(wasmUrl);
  }
  const response = await fetch(wasmUrl);
  if (!response.ok) throw new Error(`patchwave: cannot fetch ${wasmUrl}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

export class Hierarchy {
  #handle;
  constructor(handle) { this.#handle = handle; }
  get levels() { return this.#handle.levels(); }
  vertexCount(level) { return this.#handle.vertexCount(level); }
  faceCount(level) { return this.#handle.faceCount(level); }
  edgeCount(level) { return this.#handle.edgeCount(level); }
  // Uint32Array view on module memory (3 indices a face); copy it before the next call.
  faces(level) { return this.#handle.faces(level); }
  // Uint32Array of edge endpoints (2 a edge), in the implicit numbering.
  edges(level) { return this.#handle.edges(level); }
  dispose() {
    if (this.#handle) this.#handle.delete();
    this.#handle = null;
  }
}

export async function loadPatchwave({ wasmBinary } = {}) {
  const module = await createPatchwaveModule({ wasmBinary: wasmBinary ?? (await wasmBytes()) });
  return {
    module,
    buildHierarchy(baseVertexCount, faces, levels) {
      const handle = new module.Hierarchy(baseVertexCount, Uint32Array.from(faces), levels);
      const error = handle.error();
      if (error) {
        handle.delete();
        throw new Error(`patchwave: ${error}`);
      }
      return new Hierarchy(handle);
    },
  };
}
