// Patchwave decoding worker (a classic worker: Draco's decoder is a classic script; the
// Patchwave module is an ES module, loaded with import()). It holds the WebAssembly
// module, the only reader of the bundle format: the page asks it what the first bytes
// of a file tell, and hands it the bytes of the header and index, the base chunk and
// the streams. One worker serves several bundles; each lives in its own decoder. The
// messages are listed in decoder-channel.js, the page's side.
'use strict';

let pw = null;
let api = null;
let moduleReady = null;  // the Patchwave module (the probe needs no more)
const bundles = new Map();

// The parent edge of a vertex no level has yet (a new vertex's second end, until found).
const NO_VERTEX = -1;

function post(message, transfer = []) {
  self.postMessage(message, transfer);
}

// Draco's decoder, for the base mesh. The module object is a thenable: hand it on inside
// an object, then drop `then` so that promises do not try to adopt it.
async function loadDraco(dracoPath) {
  importScripts(new URL('draco_wasm_wrapper.js', dracoPath).href);
  const dracoWasm = await fetchBytes(new URL('draco_decoder.wasm', dracoPath).href);
  const { module } = await new Promise((resolve, reject) => {
    try {
      self.DracoDecoderModule({ wasmBinary: dracoWasm, onModuleLoaded: (m) => resolve({ module: m }) });
    } catch (error) {
      reject(error);
    }
  });
  delete module.then;
  return module;
}

// The Patchwave module, with Draco's decoder loading beside it: bundles can be probed
// and opened before Draco is there; the base waits for it. `ready` is sent once both are.
async function init({ wasmPath, dracoPath }) {
  const draco = loadDraco(dracoPath);
  const patchwave = (async () => {
    const [module, wasmBinary] = await Promise.all([
      import(new URL('index.mjs', wasmPath).href),
      fetchBytes(new URL('dist/patchwave.wasm', wasmPath).href),
    ]);
    api = module;
    pw = await api.loadPatchwave({ wasmBinary, draco });
  })();
  // A failure is reported where it matters: here for the module, at the base for Draco.
  Promise.all([draco, patchwave]).then(() => post({ type: 'ready' }), () => {});
  await patchwave;
}

async function fetchBytes(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`cannot fetch ${url}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

// One bundle being decoded, and what the page has been sent of it.
class Decoding {
  constructor(id, bundle, target) {
    this.id = id;
    this.bundle = bundle;
    this.depth = -1;            // the depth of the last geometry sent
    this.target = Math.max(0, Math.min(bundle.levels, target ?? Infinity));
    this.dirty = false;         // the surface changed since the last geometry sent
    this.waiting = false;       // the page has not acknowledged the last geometry yet
    this.timer = 0;
    this.received = new Map();  // stream -> {pieces, end}: what came, to feed again after suppress
    this.suppressed = new Set();
    this.failed = new Set();
    this.vertexCount = 0;       // of the last geometry sent
    this.exactShown = false;    // the exact mesh was sent last: the streams' surfaces wait
    this.exactLeft = false;     // ... and the page wants them again
  }

  feed(stream, pieces, end) {
    for (const piece of pieces) if (piece.length) this.bundle.feedStream(stream, piece);
    if (end) this.bundle.finishStream(stream);
  }
}

// The parent edge of each vertex new at `depth`, from that level's faces: an odd vertex
// (index >= V of the coarser level) has exactly two even neighbours, its edge's ends; the
// odd vertex of edge e of the coarser level is vertex V + e (nested numbering).
function parentEdges(indices, coarseVertices, vertices) {
  const parents = new Int32Array((vertices - coarseVertices) * 2).fill(NO_VERTEX);
  const note = (odd, even) => {
    const k = (odd - coarseVertices) * 2;
    if (parents[k] === NO_VERTEX) parents[k] = even;
    else if (parents[k] !== even) parents[k + 1] = even;
  };
  for (let f = 0; f < indices.length; f += 3) {
    for (let k = 0; k < 3; k++) {
      const x = indices[f + k], y = indices[f + ((k + 1) % 3)];
      if (x < coarseVertices && y >= coarseVertices) note(y, x);
      else if (y < coarseVertices && x >= coarseVertices) note(x, y);
    }
  }
  return parents;
}

function sendGeometry(b) {
  if (!b.dirty || b.waiting || !b.bundle.hasBase || b.exactShown) return;
  const started = performance.now();
  // One level deeper at a time, from the base; straight to the target after the exact mesh.
  const depth = b.depth < 0 ? (b.exactLeft ? b.target : 0) : Math.min(b.target, b.depth + 1);
  b.exactLeft = false;
  const g = b.bundle.geometry(depth);
  const positions = g.positions.slice();
  const normals = g.normals.slice();
  const message = {
    type: 'geometry', bundle: b.id, depth, vertexCount: g.vertexCount, faceCount: g.faceCount,
    positions, normals,
  };
  const transfer = [positions.buffer, normals.buffer];
  if (depth !== b.depth) {
    message.indices = g.indices.slice();
    message.patchIds = g.patchIds.slice();
    transfer.push(message.indices.buffer, message.patchIds.buffer);
    if (b.depth >= 0 && depth === b.depth + 1) {
      // One level deeper: the page starts each new vertex at the midpoint of its parent
      // edge on the surface it shows at that moment (even mid-morph), so nothing jumps.
      message.parentEdges = parentEdges(message.indices, b.vertexCount, g.vertexCount);
      transfer.push(message.parentEdges.buffer);
    }
  }
  b.vertexCount = g.vertexCount;
  b.depth = depth;
  // One more level to go: stay dirty so the next acknowledgement brings it.
  b.dirty = depth < b.target;
  b.waiting = true;
  message.decodeMs = performance.now() - started;
  post(message, transfer);
}

function schedule(b) {
  b.dirty = true;
  if (b.timer || b.waiting) return;
  // Let queued feeds in first: one decode for all of them.
  b.timer = setTimeout(() => {
    b.timer = 0;
    try {
      sendGeometry(b);
    } catch (error) {
      post({ type: 'error', bundle: b.id, message: error.message });
    }
  }, 0);
}

// The base chunk before the index is open: Draco's mesh is the depth-0 surface (the same
// vertices and faces the decoder builds from it), drawn at once. Unchecked data is not
// shown: the chunk's CRC (the index's, read early) and Draco's own checks must pass.
async function preview(id, bytes, crc) {
  const started = performance.now();
  if (pw.crc32(bytes) !== crc) return;
  let inner;
  try {
    inner = pw.baseChunkDraco(bytes);
  } catch {
    return;  // not a base chunk after all: the index will say what is wrong
  }
  const { positions, faces } = api.decodeDracoMesh(await pw.draco(), bytes.subarray(inner.offset, inner.offset + inner.length));
  const normals = api.vertexNormals(positions, faces);
  const patchIds = new Uint16Array(positions.length / 3);
  post({
    type: 'geometry', bundle: id, preview: true, depth: 0, vertexCount: positions.length / 3, faceCount: faces.length / 3,
    positions, normals, indices: faces, patchIds, decodeMs: performance.now() - started,
  }, [positions.buffer, normals.buffer, faces.buffer, patchIds.buffer]);
}

// A stream's next bytes. A damaged stream costs only its own region: it is dropped and
// the page told; the rest goes on.
function feed(b, { stream, bytes, end }) {
  if (b.failed.has(stream)) return;
  let kept = b.received.get(stream);
  if (!kept) b.received.set(stream, (kept = { pieces: [], end: false }));
  kept.pieces.push(bytes);
  kept.end ||= end;
  if (b.suppressed.has(stream)) return;
  try {
    b.feed(stream, [bytes], end);
  } catch (error) {
    b.failed.add(stream);
    b.received.delete(stream);
    try { b.bundle.dropStream(stream); } catch { /* already unusable */ }
    post({ type: 'streamError', bundle: b.id, stream, message: error.message });
  }
  schedule(b);
}

// The streams now set aside are dropped; those set aside before and no longer are fed
// again from what had arrived.
function suppress(b, { streams }) {
  const next = new Set(streams);
  for (const s of next) if (!b.suppressed.has(s) && !b.failed.has(s)) b.bundle.dropStream(s);
  for (const s of b.suppressed) {
    const kept = b.received.get(s);
    if (!next.has(s) && !b.failed.has(s) && kept) b.feed(s, kept.pieces, kept.end);
  }
  b.suppressed = next;
  schedule(b);
}

async function setBase(b, { bytes }) {
  const started = performance.now();
  await b.bundle.setBase(bytes);
  const counts = Array.from({ length: b.bundle.levels + 1 }, (_, j) => [b.bundle.vertexCount(j), b.bundle.faceCount(j)]);
  post({ type: 'based', bundle: b.id, ms: performance.now() - started, counts });
  schedule(b);
}

// The exact tail's chunk (FORMAT.md): checked by the module, decoded by Draco, sent as a
// surface of its own (the input's connectivity: no patches). The streams' surfaces wait
// until the page asks for them again ('progressive'). A damaged tail costs only the tail.
async function exact(b, { bytes }) {
  const started = performance.now();
  let g;
  try {
    g = await b.bundle.decodeExact(bytes);
  } catch (error) {
    post({ type: 'exactError', bundle: b.id, message: error.message });
    return;
  }
  b.exactShown = true;
  clearTimeout(b.timer);
  b.timer = 0;
  const patchIds = new Uint16Array(g.vertexCount);
  post({
    type: 'geometry', bundle: b.id, exact: true, depth: b.bundle.levels, vertexCount: g.vertexCount,
    faceCount: g.faceCount, positions: g.positions, normals: g.normals, indices: g.indices, patchIds,
    decodeMs: performance.now() - started,
  }, [g.positions.buffer, g.normals.buffer, g.indices.buffer, patchIds.buffer]);
}

// Back to the streams' surface after the exact mesh: sent anew from the base up.
function progressive(b) {
  if (!b.exactShown) return;
  b.exactShown = false;
  b.exactLeft = true;
  b.waiting = false;
  b.depth = -1;
  schedule(b);
}

// Messages about one open bundle.
const onBundle = {
  base: setBase,
  feed,
  suppress,
  exact,
  progressive,
  target(b, { depth }) {
    b.target = Math.max(0, Math.min(b.bundle.levels, depth));
    schedule(b);
  },
  ack(b) {
    b.waiting = false;
    if (b.dirty) schedule(b);
  },
  close(b) {
    clearTimeout(b.timer);
    b.bundle.dispose();
    bundles.delete(b.id);
  },
};

async function handle(message) {
  const { type, bundle: id } = message;
  if (type === 'init') {
    moduleReady ??= init(message);
    return moduleReady;
  }
  await moduleReady;
  if (type === 'probe') {
    try {
      post({ type: 'probed', bundle: id, prefix: pw.bundlePrefix(message.bytes) });
    } catch (error) {
      post({ type: 'probed', bundle: id, error: error.message });
    }
  } else if (type === 'preview') {
    try {
      await preview(id, message.bytes, message.crc32);
    } finally {
      post({ type: 'previewed', bundle: id });
    }
  } else if (type === 'open') {
    const bundle = pw.openBundle(message.bytes);
    bundles.set(id, new Decoding(id, bundle, message.target));
    post({ type: 'opened', bundle: id, index: bundle.index, baseRange: bundle.baseRange });
  } else if (bundles.has(id)) {
    await onBundle[type]?.(bundles.get(id), message);  // (a bundle closed meanwhile: nothing)
  }
}

// Messages are handled one after another, in order (the base before the first feed).
let queue = Promise.resolve();
self.onmessage = (event) => {
  const message = event.data;
  queue = queue.then(() => handle(message)).catch((error) => {
    post({ type: 'error', bundle: message.bundle, stage: message.type, message: error.message });
  });
};
