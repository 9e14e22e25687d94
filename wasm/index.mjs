// Patchwave decoder for JavaScript: loads the WebAssembly module and wraps its classes so
// that failures surface as Error objects with the decoder's message.
//
//   import { loadPatchwave } from 'patchwave-wasm';
//   const pw = await loadPatchwave();                  // Node: reads dist/patchwave.wasm
//   const { needed } = pw.bundlePrefix(firstBytes);    // what more the first bytes need
//   const need = pw.headerAndIndexSize(firstBytes);    // bytes of header + index
//   const bundle = pw.openBundle(headerAndIndexBytes);
//   bundle.index.patches[0].truncation;                // plain objects
//   await bundle.setBase(baseChunkBytes);              // Draco, decoded in JavaScript
//   bundle.feedStream(s, someBytes); ... bundle.finishStream(s);  // any piece sizes; resumes
//   bundle.streamsOfPatch(p);                          // a patch's stream and its seams'
//   bundle.geometryPatches([3, 0, -1]);                // a depth per patch, stitched
//   const g = bundle.geometry();                       // views on module memory
//   g.positions; g.normals; g.indices; g.patchIds;
//   const tail = bundle.exactRange;                    // the exact tail, if any: last
//   const exact = await bundle.decodeExact(tailBytes); // the input mesh, Draco in JS
//   bundle.dispose();
//
// The bundle format is read by the module alone (codec/bundle/, codec/decode/): sizes,
// offsets, CRCs, the base chunk's wrapper and the fetch order all come from its exports.
//
// Views are invalidated (length 0) by the next call that may grow module memory: every
// method of a Bundle but `index`, `levels` and the counters. Copy (`.slice()`) what must
// outlive that.
const wasmUrl = new URL('./dist/patchwave.wasm', import.meta.url);
const isNode = typeof process !== 'undefined' && !!process.versions?.node;

async function wasmBytes() {
  if (isNode) {
    const { readFile } = await import('node:fs/promises');
    return readFile(wasmUrl);
  }
  const response = await fetch(wasmUrl);
  if (!response.ok) throw new Error(`patchwave: cannot fetch ${wasmUrl}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

// Instantiates the module (a standalone .wasm: no Emscripten glue) and runs its static
// constructors. Its imports: the new handler's way out (bindings.cpp), the note that memory
// grew (heap views are remade when they see it), and exit, which only abort() calls.
async function instantiate(bytes) {
  const imports = {
    env: {
      pw_out_of_memory() { throw new Error('patchwave: out of memory'); },
      emscripten_notify_memory_growth() {},
    },
    wasi_snapshot_preview1: { proc_exit(code) { throw new Error(`patchwave: the module aborted (exit ${code})`); } },
  };
  const { instance } = await WebAssembly.instantiate(bytes, imports);
  const exports = instance.exports;
  exports._initialize();
  let heap = new Uint8Array(exports.memory.buffer);
  return {
    exports,
    // Module memory as bytes, made again once memory has grown (the old view is detached).
    get HEAPU8() {
      if (heap.buffer !== exports.memory.buffer) heap = new Uint8Array(exports.memory.buffer);
      return heap;
    },
  };
}

function fail(message) {
  throw new Error(`patchwave: ${message}`);
}

function check(message) {
  if (message) fail(message);
}

function asBytes(bytes, what) {
  if (bytes instanceof Uint8Array) return bytes;
  if (bytes instanceof ArrayBuffer) return new Uint8Array(bytes);
  if (ArrayBuffer.isView(bytes)) return new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  fail(`${what} must be a Uint8Array, ArrayBuffer or typed array`);
}

function patchNumber(patch, count) {
  if (!Number.isInteger(patch) || patch < 0 || patch >= count) fail(`no patch ${patch} (the bundle has ${count})`);
  return patch;
}

function streamNumber(stream, count) {
  if (!Number.isInteger(stream) || stream < 0 || stream >= count) fail(`no stream ${stream} (the bundle has ${count})`);
  return stream;
}

// The module's C exports (wasm/bindings.cpp) behind the names index.mjs calls. Bytes go
// in through its two input buffers; answers come back as tagged values (wasm/values.h)
// that readValue() turns into plain objects, strings and typed arrays.
const arrayTypes = [Uint8Array, Uint16Array, Int32Array, Uint32Array, Float32Array, Float64Array];
const utf8 = new TextDecoder();

function readValue(module, at) {
  const { buffer } = module.HEAPU8;
  const bytes = new Uint8Array(buffer);
  const data = new DataView(buffer);
  const word = () => { at += 4; return data.getUint32(at - 4, true); };
  const text = () => { const n = word(); at += n; return utf8.decode(bytes.subarray(at - n, at)); };
  const value = () => {
    switch (bytes[at++]) {
      case 0: return null;
      case 1: return false;
      case 2: return true;
      case 3: at += 8; return data.getFloat64(at - 8, true);
      case 4: return text();
      case 5: {
        const out = [];
        while (bytes[at] !== 7) out.push(value());
        at++;
        return out;
      }
      case 6: {
        const out = {};
        while (bytes[at++] !== 7) out[text()] = value();
        return out;
      }
      case 8: {
        const Type = arrayTypes[bytes[at++]];
        const pointer = word();
        return new Type(buffer, pointer, word());
      }
      default: {  // 9: a copy
        const Type = arrayTypes[bytes[at++]];
        const n = word() * Type.BYTES_PER_ELEMENT;
        at += n;
        return new Type(bytes.slice(at - n, at).buffer);
      }
    }
  };
  return value();
}

function nativeModule(module) {
  const put = (slot, array) => {
    const bytes = new Uint8Array(array.buffer, array.byteOffset, array.byteLength);
    // The slot first: making it may grow memory, which detaches a view taken before.
    const pointer = module.exports.pw_input(slot, bytes.length);
    module.HEAPU8.set(bytes, pointer);
  };
  const answer = (pointer) => readValue(module, pointer);
  // A call into a handle. A failed allocation leaves the call by a JavaScript error
  // (bindings.cpp): the handle's state is unknown then, so it is given up, unfreed.
  const handleCalls = (prefix) => class {
    #p;
    constructor(pointer) { this.#p = pointer; }
    native(name, ...args) {
      if (!this.#p) fail('out of memory');
      try {
        return module.exports[`pw_${prefix}_${name}`](this.#p, ...args);
      } catch (error) {
        this.#p = 0;
        throw error;
      }
    }
    call(name, ...args) { return answer(this.native(name, ...args)); }
    delete() {
      if (this.#p) module.exports[`pw_${prefix}_delete`](this.#p);
      this.#p = 0;
    }
  };
  class BundleDecoder extends handleCalls('bundle') {
    constructor() { super(module.exports.pw_bundle_new()); }
    open(bytes) { put(0, bytes); return this.call('open'); }
    openFile(bytes) { put(0, bytes); return this.call('open_file'); }
    feedFile() { return this.call('feed_file'); }
    index() { return this.call('index'); }
    baseRange() { return this.call('base_range'); }
    checkBaseChunk(bytes) { put(0, bytes); return this.call('check_base_chunk'); }
    checkExactChunk(bytes) { put(0, bytes); return this.call('check_exact_chunk'); }
    setBaseMesh(positions, faces) { put(0, positions); put(1, faces); return this.call('set_base_mesh'); }
    hasBase() { return !!this.native('has_base'); }
    streamsOfPatch(patch) { return this.call('streams_of_patch', patch); }
    feedStream(s, bytes) { put(0, bytes); return this.call('feed_stream', s); }
    finishStream(s) { return this.call('finish_stream', s); }
    dropStream(s) { return this.call('drop_stream', s); }
    streamBytesReceived(s) { return this.native('stream_bytes_received', s); }
    streamFinished(s) { return !!this.native('stream_finished', s); }
    decode(depth) { return this.call('decode', depth); }
    decodePatches(depths, depth) { put(0, depths); return this.call('decode_patches', depth); }
    patchDetailDepths() { return this.call('patch_detail_depths'); }
    vertexParents() { return this.call('vertex_parents'); }
    depth() { return this.native('depth'); }
    vertexCount(level) { return this.native('vertex_count', level); }
    faceCount(level) { return this.native('face_count', level); }
    meshVertexCount() { return this.native('mesh_vertex_count'); }
    meshFaceCount() { return this.native('mesh_face_count'); }
    surface() { return this.call('surface'); }
  }
  class Hierarchy extends handleCalls('hierarchy') {
    constructor(baseVertexCount, faces, levels) {
      put(0, faces);
      super(module.exports.pw_hierarchy_new(baseVertexCount, levels));
    }
    error() { return this.call('error'); }
    levels() { return this.native('levels'); }
    vertexCount(level) { return this.native('vertex_count', level); }
    faceCount(level) { return this.native('face_count', level); }
    edgeCount(level) { return this.native('edge_count', level); }
    faces(level) { return this.call('faces', level); }
    edges(level) { return this.call('edges', level); }
  }
  const withBytes = (name) => (bytes) => { put(0, bytes); return module.exports[name](); };
  return {
    BundleDecoder, Hierarchy,
    headerAndIndexSize: (bytes) => answer(withBytes('pw_header_and_index_size')(bytes)),
    bundlePrefix: (bytes) => answer(withBytes('pw_bundle_prefix')(bytes)),
    baseChunkDraco: (bytes) => answer(withBytes('pw_base_chunk_draco')(bytes)),
    crc32: withBytes('pw_crc32'),
    fetchGrants(order, streams, budget, flags) {
      put(0, order);
      if (flags) put(1, flags);
      return result(answer(module.exports.pw_fetch_grants(streams, budget, flags ? 1 : 0)));
    },
    heapInUse: () => module.exports.pw_heap_in_use(),
    get memoryBytes() { return module.HEAPU8.length; },
  };
}

// The module's answer as a value: its {error} thrown as an Error.
function result(r) {
  check(r?.error);
  return r;
}

// The module last loaded: the deprecated free fetchGrants() needs one (an index comes from one).
let lastModule = null;

// Bytes of each stream that a client spending `budget` stream bytes in the index's fetch
// order gets (the module's fetchGrants); `allowed(stream)` may skip streams.
function grantsOf(module, index, budget, allowed) {
  const streams = index.patches.length + index.seams.length;
  const order = Uint32Array.from(index.fetchOrder.flatMap((step) => [step.stream, step.bytes]));
  const flags = allowed ? Uint8Array.from({ length: streams }, (_, s) => (allowed(s) ? 1 : 0)) : null;
  return module.fetchGrants(order, streams, budget, flags);
}

/** @deprecated use pw.fetchGrants(index, budget, allowed) or bundle.fetchGrants(budget, allowed) */
export function fetchGrants(index, budget, allowed) {
  if (!lastModule) fail('fetchGrants: no module loaded (call loadPatchwave() first)');
  return grantsOf(lastModule, index, budget, allowed);
}

// The Draco decoder: the one given, else npm's draco3d (Node, or a bundler that resolves it).
async function dracoModule(given) {
  if (given) return given;
  let draco3d;
  try {
    draco3d = await import('draco3d');
  } catch (error) {
    fail(`no Draco decoder: pass loadPatchwave({ draco }) or install draco3d (${error.message})`);
  }
  const create = draco3d.createDecoderModule ?? draco3d.default?.createDecoderModule;
  return create({});
}

// Positions (float32, 3 a vertex) and faces (uint32, 3 a face) of a Draco mesh, in Draco's
// vertex and face order, exactly as the native decoder reads them. `what` names the mesh
// in messages.
export function decodeDracoMesh(draco, bytes, what = 'base mesh') {
  const decoder = new draco.Decoder();
  const mesh = new draco.Mesh();
  let pointer = 0;
  try {
    const status = decoder.DecodeArrayToMesh(bytes, bytes.length, mesh);
    if (!status.ok() || mesh.ptr === 0) fail(`${what}: Draco: ${status.error_msg()}`);
    const id = decoder.GetAttributeId(mesh, draco.POSITION);
    if (id < 0) fail(`${what}: no 3-component positions`);
    const attribute = decoder.GetAttribute(mesh, id);
    if (attribute.num_components() !== 3) fail(`${what}: no 3-component positions`);
    const values = mesh.num_points() * 3;
    const indices = mesh.num_faces() * 3;
    pointer = draco._malloc(Math.max(values, indices) * 4);
    if (!decoder.GetAttributeDataArrayForAllPoints(mesh, attribute, draco.DT_FLOAT32, values * 4, pointer))
      fail(`${what}: unreadable positions`);
    const positions = new Float32Array(draco.HEAPF32.buffer, pointer, values).slice();
    if (!decoder.GetTrianglesUInt32Array(mesh, indices * 4, pointer)) fail(`${what}: unreadable faces`);
    const faces = new Uint32Array(draco.HEAPU32.buffer, pointer, indices).slice();
    return { positions, faces };
  } finally {
    if (pointer) draco._free(pointer);
    draco.destroy(mesh);
    draco.destroy(decoder);
  }
}

// Unit area-weighted vertex normals of a float mesh (3 a vertex; (0, 0, 1) where the sum
// of a vertex's face normals vanishes), as the module computes them for its surfaces.
export function vertexNormals(positions, faces) {
  const normals = new Float32Array(positions.length);
  for (let f = 0; f < faces.length; f += 3) {
    const a = faces[f] * 3, b = faces[f + 1] * 3, c = faces[f + 2] * 3;
    const ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
    const vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
    const n = [uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx];
    for (const v of [a, b, c]) for (let k = 0; k < 3; k++) normals[v + k] += n[k];
  }
  for (let i = 0; i < normals.length; i += 3) {
    const l = Math.hypot(normals[i], normals[i + 1], normals[i + 2]);
    if (l > 0) {
      normals[i] /= l; normals[i + 1] /= l; normals[i + 2] /= l;
    } else {
      normals[i] = 0; normals[i + 1] = 0; normals[i + 2] = 1;
    }
  }
  return normals;
}

// The exact mesh as a surface: Draco's positions and faces, vertex normals. Plain arrays
// (not views on module memory).
function exactSurface({ positions, faces }) {
  return {
    vertexCount: positions.length / 3, faceCount: faces.length / 3,
    positions, normals: vertexNormals(positions, faces), indices: faces,
  };
}

// One bundle being decoded. Made by Patchwave.openBundle().
export class Bundle {
  #pw;
  #handle;
  #index;
  #base;

  constructor(pw, handle) {
    this.#pw = pw;
    this.#handle = handle;
    this.#index = result(handle.index());
    const { offset, length } = result(handle.baseRange());
    this.#base = { offset, length };
  }

  #live() {
    if (!this.#handle) fail('the bundle was disposed');
    return this.#handle;
  }

  // The index: counts, box, chunks (kind, crc32, offset, length) and patches (chunk,
  // offset, length, cluster, filter, normalShift, flags, complete, step, box, cone,
  // truncation: [{bytes, rmsError}]). Plain objects; they stay valid after dispose().
  get index() { return this.#index; }
  get levels() { return this.#index.levels; }
  get patchCount() { return this.#index.patches.length; }
  get seamCount() { return this.#index.seams.length; }
  // Streams: patches 0 .. patchCount-1, then seams (index.seams[s - patchCount]).
  get streamCount() { return this.#index.patches.length + this.#index.seams.length; }
  // The index record of a stream (a patch or a seam): offset, length, truncation, ...
  stream(s) {
    streamNumber(s, this.streamCount);
    return s < this.patchCount ? this.#index.patches[s] : this.#index.seams[s - this.patchCount];
  }
  // The streams patch `patch` needs: its own, then its seams' (after setBase).
  streamsOfPatch(patch) { return result(this.#live().streamsOfPatch(patchNumber(patch, this.patchCount))); }
  // The byte range of the base chunk in the file: [offset, offset + length).
  get baseRange() { return { ...this.#base }; }
  get hasBase() { return this.#live().hasBase(); }

  // The base chunk's bytes (as in the file): checked against the index, Draco decoded
  // in JavaScript, and handed to the decoder, which builds the hierarchy.
  async setBase(chunkBytes) {
    const bytes = asBytes(chunkBytes, 'base chunk');
    const draco = await this.#pw.draco();
    const range = result(this.#live().checkBaseChunk(bytes));
    const mesh = decodeDracoMesh(draco, bytes.subarray(range.offset, range.offset + range.length));
    this.setBaseMesh(mesh.positions, mesh.faces);
  }

  // The exact mesh (FORMAT.md): null, or {kind, positionBits, vertices, faces, rms}: kind
  // 'tail', the exact tail after every stream (with its chunk, offset, length, crc32), or
  // 'base', an exact-only bundle whose base (geometry(0)) is the exact mesh.
  get exact() { return this.#index.exact; }
  // The exact tail's byte range in the file, [offset, offset + length), or null.
  get exactRange() {
    const x = this.#index.exact;
    return x?.kind === 'tail' ? { offset: x.offset, length: x.length, crc32: x.crc32 } : null;
  }

  // The exact tail's bytes (as in the file): checked against the index by the module,
  // decoded by Draco in JavaScript. Returns {vertexCount, faceCount, positions (Float32Array),
  // normals, indices (Uint32Array)}: the input's own connectivity, no patches.
  async decodeExact(chunkBytes) {
    const bytes = asBytes(chunkBytes, 'exact tail');
    const draco = await this.#pw.draco();
    const range = result(this.#live().checkExactChunk(bytes));
    return exactSurface(decodeDracoMesh(draco, bytes.subarray(range.offset, range.offset + range.length), 'exact tail'));
  }

  // The base mesh already decoded: float32 x, y, z a vertex and 3 indices a face, in
  // Draco's vertex and face order.
  setBaseMesh(positions, faces) {
    if (!(positions instanceof Float32Array)) fail('base positions must be a Float32Array');
    check(this.#live().setBaseMesh(positions, Uint32Array.from(faces)));
  }

  // Streams, patches' and seams' (numbered as in `stream(s)`): the next bytes of stream
  // `s` (any piece size; decoding resumes), the end of it (length and CRC checked), and
  // forgetting a damaged one (synthesised without details until fed anew).
  feedStream(s, bytes) {
    check(this.#live().feedStream(streamNumber(s, this.streamCount), asBytes(bytes, 'stream bytes')));
  }
  finishStream(s) { check(this.#live().finishStream(streamNumber(s, this.streamCount))); }
  dropStream(s) { check(this.#live().dropStream(streamNumber(s, this.streamCount))); }
  streamBytesReceived(s) { return this.#live().streamBytesReceived(streamNumber(s, this.streamCount)); }
  streamFinished(s) { return this.#live().streamFinished(streamNumber(s, this.streamCount)); }
  // Seam-numbered shorthands (seam k is stream patchCount + k).
  feedSeam(k, bytes) { this.feedStream(this.patchCount + streamNumber(k, this.seamCount), bytes); }
  finishSeam(k) { this.finishStream(this.patchCount + streamNumber(k, this.seamCount)); }
  dropSeam(k) { this.dropStream(this.patchCount + streamNumber(k, this.seamCount)); }

  // Bytes of each stream that `budget` stream bytes buy in the index's fetch order (the
  // encoder's rate-distortion order); `allowed(stream)` may skip streams.
  fetchGrants(budget, allowed) { return grantsOf(this.#pw.module, this.#index, budget, allowed); }

  // Patch-numbered names of the stream calls (patch p's own stream is stream p).
  /** @deprecated use feedStream */
  feed(patch, bytes) { this.feedStream(patchNumber(patch, this.patchCount), bytes); }
  /** @deprecated use finishStream */
  finish(patch) { this.finishStream(patchNumber(patch, this.patchCount)); }
  /** @deprecated use dropStream */
  drop(patch) { this.dropStream(patchNumber(patch, this.patchCount)); }
  /** @deprecated use streamBytesReceived */
  bytesReceived(patch) { return this.streamBytesReceived(patchNumber(patch, this.patchCount)); }
  /** @deprecated use streamFinished */
  finished(patch) { return this.streamFinished(patchNumber(patch, this.patchCount)); }

  vertexCount(level) { return this.#live().vertexCount(level); }
  faceCount(level) { return this.#live().faceCount(level); }

  // The surface at `depth` (0..levels; default the finest) from what has arrived:
  //   positions  Float32Array, x y z a vertex
  //   normals    Float32Array, unit area-weighted vertex normals
  //   indices    Uint32Array, 3 a face (counter-clockwise as in the base)
  //   patchIds   Uint16Array, the patch of each vertex
  //   positions64 (getter) Float64Array, the decoder's exact positions
  // All are views on module memory, valid until the next call that may grow it.
  geometry(depth = -1) {
    const handle = this.#live();
    if (!Number.isInteger(depth)) fail(`depth ${depth} is not an integer`);
    check(handle.decode(depth));
    const shown = handle.depth();
    return surfaceOf(handle, shown, handle.vertexCount(shown), handle.faceCount(shown));
  }

  // The surface with a depth per patch: patchDepth[p] (0..levels, -1 or missing: the
  // finest; `depth` for patches not listed). Neighbours at different depths are
  // stitched without cracks. A patch whose streams were not fed is the subdivision
  // surface without details (the paper's smooth patches); depth 0 is its base faces.
  // Same arrays as geometry(); patchIds from each vertex's first face.
  geometryPatches(patchDepth = [], depth = -1) {
    const handle = this.#live();
    if (!Number.isInteger(depth)) fail(`depth ${depth} is not an integer`);
    const depths = Int32Array.from(patchDepth, (d) => (Number.isInteger(d) ? d : fail(`depth ${d} is not an integer`)));
    check(handle.decodePatches(depths, depth));
    return surfaceOf(handle, -1, handle.meshVertexCount(), handle.meshFaceCount());
  }

  // Per patch (Int32Array), the depth its decoded details reach so far: 1 + the deepest
  // level with a nonzero detail in its streams (its own and its seams'); 0 with none.
  // A renderer draws a patch no deeper than this until its data says more.
  patchDetailDepths() { return result(this.#live().patchDetailDepths()); }

  // The parent edge of every vertex above the base (Uint32Array, its two ends a vertex,
  // for vertices baseVertices .. vertexCount(levels) - 1 in order): a new vertex of
  // level j + 1 starts at the middle of that edge of level j, as a geomorph needs.
  vertexParents() { return result(this.#live().vertexParents()); }

  // Frees the decoder's memory. The bundle cannot be used afterwards.
  dispose() {
    if (this.#handle) this.#handle.delete();
    this.#handle = null;
  }
}

// The arrays of the surface the module synthesised last (views on its memory).
function surfaceOf(handle, depth, vertexCount, faceCount) {
  const { positions, normals, indices, patchIds } = result(handle.surface());
  return {
    depth, vertexCount, faceCount, positions, normals, indices, patchIds,
    get positions64() { return result(handle.surface()).positions64; },
  };
}

// A stream the whole-file flow dropped: {stream, message} (and `patch`, its old name).
function damagedStream(stream, note) {
  return {
    stream,
    message: `patchwave: ${note}`,
    /** @deprecated use stream */
    get patch() { return stream; },
  };
}

export class Hierarchy {
  #handle;
  constructor(handle) { this.#handle = handle; }
  get levels() { return this.#handle.levels(); }
  vertexCount(level) { return this.#handle.vertexCount(level); }
  faceCount(level) { return this.#handle.faceCount(level); }
  edgeCount(level) { return this.#handle.edgeCount(level); }
  // Uint32Array view on module memory (3 indices a face); copy it before the next call.
  faces(level) { return result(this.#handle.faces(level)); }
  // Uint32Array of edge endpoints (2 a edge), in the implicit numbering.
  edges(level) { return result(this.#handle.edges(level)); }
  dispose() {
    if (this.#handle) this.#handle.delete();
    this.#handle = null;
  }
}

// Loads the module. Options: wasmBinary (the .wasm bytes; default: dist/patchwave.wasm,
// read or fetched), draco (a Draco decoder module, or a promise of one, e.g. from
// draco3d.createDecoderModule(); default: npm's draco3d, loaded when first needed).
export async function loadPatchwave({ wasmBinary, draco } = {}) {
  const module = nativeModule(await instantiate(wasmBinary ?? (await wasmBytes())));
  lastModule = module;
  let dracoPromise = null;
  // The exact tail of a file decoded whole, when its bytes are all there: the surface, or
  // the message of its damage (it costs only the tail), as native decoding reports it.
  async function exactOfFile(bundle, bytes) {
    const tail = bundle.exactRange;
    if (!tail || tail.offset + tail.length > bytes.length) return {};
    try {
      return { geometry: await bundle.decodeExact(bytes.subarray(tail.offset, tail.offset + tail.length)) };
    } catch (error) {
      return { error: `patchwave: exact tail (chunk ${bundle.exact.chunk}) dropped: ${error.message.replace(/^patchwave: /, '')}` };
    }
  }
  // A whole file in memory, or its first bytes: opened in C++ (header, index, the base
  // chunk's CRC and wrapper), its base decoded by Draco in JavaScript and set, then every
  // stream fed as far as the bytes go (C++ again: openBundleFile, feedBundleFile), and the
  // exact tail decoded when it is all there (Draco in JavaScript).
  async function decodeFile(file, maxBytes, exact) {
    const all = asBytes(file, 'bundle');
    const bytes = all.subarray(0, Math.min(all.length, maxBytes));
    const handle = new module.BundleDecoder();
    let bundle = null;
    try {
      const base = result(handle.openFile(bytes));
      bundle = new Bundle(pw, handle);
      // `bytes` is the caller's memory: no module view to lose while Draco loads.
      const mesh = decodeDracoMesh(await pw.draco(), bytes.subarray(base.offset, base.offset + base.length));
      bundle.setBaseMesh(mesh.positions, mesh.faces);
      const report = result(handle.feedFile());
      bundle.damaged = report.damaged.map((s, k) => damagedStream(s, report.notes[k]));
      bundle.bytesUsed = report.bytesUsed;
      const tail = exact ? await exactOfFile(bundle, bytes) : {};
      bundle.exactGeometry = tail.geometry ?? null;
      bundle.exactError = tail.error ?? null;
      if (tail.geometry) bundle.bytesUsed = bundle.exactRange.offset + bundle.exactRange.length;
      return bundle;
    } catch (error) {
      if (bundle) bundle.dispose();
      else handle.delete();
      throw error;
    }
  }
  const pw = {
    module,
    // The Draco decoder module in use (loaded on first call).
    draco() {
      dracoPromise ??= dracoModule(draco);
      return dracoPromise;
    },
    // Bytes of header + index, from the first bytes of a bundle (the header at least).
    headerAndIndexSize(first) {
      return result(module.headerAndIndexSize(asBytes(first, 'header'))).size;
    },
    // What the first bytes of a bundle tell before its index is whole: {needed (first
    // bytes that tell more; 0 when all is known), headerAndIndexSize, fileSize, base
    // ({offset, length, crc32} of the base chunk, or null while unknown)}.
    bundlePrefix(first) {
      return result(module.bundlePrefix(asBytes(first, 'bundle prefix')));
    },
    // CRC-32 of some bytes, as the bundle's checksums are computed.
    crc32(bytes) { return module.crc32(asBytes(bytes, 'bytes')); },
    // {offset, length} of the Draco bitstream inside a base chunk's bytes.
    baseChunkDraco(chunkBytes) {
      const { offset, length } = result(module.baseChunkDraco(asBytes(chunkBytes, 'base chunk')));
      return { offset, length };
    },
    // Bytes of each stream that `budget` stream bytes buy in an index's fetch order.
    fetchGrants(index, budget, allowed) { return grantsOf(module, index, budget, allowed); },
    // A bundle from its header and index bytes (more bytes may follow; they are ignored).
    openBundle(bytes) {
      const handle = new module.BundleDecoder();
      const error = handle.open(asBytes(bytes, 'header and index'));
      if (error) {
        handle.delete();
        fail(error);
      }
      return new Bundle(pw, handle);
    },
    // A whole bundle file, or its first `maxBytes` bytes, as the native `patchwave decode`
    // reads it: header and index, base, then whatever of each stream is there. A damaged
    // stream costs only its own details: it is dropped and listed in `bundle.damaged`. With
    // its exact tail whole, `bundle.exactGeometry` is the exact mesh (as decodeExact()
    // gives it; `exact: false` skips it, as `decode --progressive` does); a damaged tail is
    // dropped, `bundle.exactError` saying why.
    async decodeBundle(file, { maxBytes = Infinity, exact = true } = {}) {
      return decodeFile(file, maxBytes, exact);
    },
    buildHierarchy(baseVertexCount, faces, levels) {
      const handle = new module.Hierarchy(baseVertexCount, Uint32Array.from(faces), levels);
      const error = handle.error();
      if (error) {
        handle.delete();
        fail(error);
      }
      return new Hierarchy(handle);
    },
    // Bytes the module's allocator has handed out, and the size of its memory.
    heapInUse() { return module.heapInUse(); },
    get memoryBytes() { return module.memoryBytes; },
  };
  return pw;
}
