// Patchwave decoding worker (a classic worker: Draco's decoder is a classic script; the
// Patchwave module is an ES module, loaded with import()). One worker serves several
// bundles; each lives in its own decoder. Messages (all carry `bundle`, a number):
//   init {wasmPath, dracoPath}            -> ready | error
//   open {bytes}                          -> opened {index} | error
//   base {bytes}                          -> geometry (depth 0) | error
//   feed {stream, bytes, end}             -> (geometry later) | streamError {stream, message}
//   suppress {streams}                    streams shown without details (kept, re-fed later)
//   target {depth}                        finest depth to show (default: the bundle's levels)
//   ack                                   the last geometry is applied; send the next
//   close
// Geometry goes out one level deeper at a time, so the page can morph each step, and
// only after the page acknowledged the previous one (no queue of stale surfaces).
/* eslint-env worker */
'use strict';

let pw = null;
let api = null;
let ready = null;
const bundles = new Map();

function post(message, transfer = []) {
  self.postMessage(message, transfer);
}

async function init({ wasmPath, dracoPath }) {
  // Draco's decoder and the Patchwave module load side by side.
  const dracoReady = (async () => {
    importScripts(new URL('draco_wasm_wrapper.js', dracoPath).href);
    const dracoWasm = await fetchBytes(new URL('draco_decoder.wasm', dracoPath).href);
    const m = await new Promise((resolve, reject) => {
      try {
        // The module object is a thenable: hand it on inside an object, then drop `then`
        // so that promises do not try to adopt it.
        self.DracoDecoderModule({ wasmBinary: dracoWasm, onModuleLoaded: (module) => resolve({ module }) });
      } catch (error) {
        reject(error);
      }
    }).then(({ module }) => module);
    delete m.then;
    return { m };
  })();
  const [module, wasmBinary] = await Promise.all([
    import(new URL('index.mjs', wasmPath).href),
    fetchBytes(new URL('dist/patchwave.wasm', wasmPath).href),
  ]);
  api = module;
  const { m: draco } = await dracoReady;
  pw = await api.loadPatchwave({ wasmBinary, draco });
}

async function fetchBytes(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`cannot fetch ${url}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

// Stream ids: 'p<k>' for patch k, 's<k>' for seam k (seams once bundles have them).
function feedStream(b, stream, bytes) {
  const [kind, k] = [stream[0], Number(stream.slice(1))];
  if (kind === 'p') b.bundle.feed(k, bytes);
  else if (typeof b.bundle.feedSeam === 'function') b.bundle.feedSeam(k, bytes);
  else throw new Error(`patchwave: seam streams are not supported by this decoder`);
}
function finishStream(b, stream) {
  const [kind, k] = [stream[0], Number(stream.slice(1))];
  if (kind === 'p') b.bundle.finish(k);
  else b.bundle.finishSeam?.(k);
}
function dropStream(b, stream) {
  const [kind, k] = [stream[0], Number(stream.slice(1))];
  if (kind === 'p') b.bundle.drop(k);
  else b.bundle.dropSeam?.(k);
}

// The parent edge of each vertex new at `depth`, from that level's faces: an odd vertex
// (index >= V of the coarser level) has exactly two even neighbours, its edge's ends; the
// odd vertex of edge e of the coarser level is vertex V + e (nested numbering).
function parentEdges(indices, coarseVertices, vertices) {
  const parents = new Uint32Array((vertices - coarseVertices) * 2).fill(0xffffffff);
  const note = (odd, even) => {
    const k = (odd - coarseVertices) * 2;
    if (parents[k] === 0xffffffff) parents[k] = even;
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
  if (!b.dirty || b.waiting || !b.bundle.hasBase) return;
  const started = performance.now();
  const depth = b.depth < 0 ? 0 : Math.min(b.target, b.depth + 1);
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
  if (b.timer) return;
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
// shown: the chunk's CRC and Draco's own checks must pass.
async function preview(id, bytes, crc) {
  const started = performance.now();
  if (crc32(bytes) !== crc) return;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const length = view.getUint32(4, true);
  if (view.getUint8(0) !== 0 || 8 + length > bytes.length) return;
  const mesh = api.decodeDracoMesh(await pw.draco(), bytes.subarray(8, 8 + length));
  const { positions, faces } = mesh;
  const normals = new Float32Array(positions.length);
  for (let f = 0; f < faces.length; f += 3) {
    const a = faces[f] * 3, b = faces[f + 1] * 3, c = faces[f + 2] * 3;
    const ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
    const vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
    const n = [uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx];
    for (const v of [a, b, c]) for (let k = 0; k < 3; k++) normals[v + k] += n[k];
  }
  for (let i = 0; i < normals.length; i += 3) {
    const l = Math.hypot(normals[i], normals[i + 1], normals[i + 2]) || 1;
    normals[i] /= l; normals[i + 1] /= l; normals[i + 2] /= l;
  }
  const patchIds = new Uint16Array(positions.length / 3);
  post({
    type: 'geometry', bundle: id, preview: true, depth: 0, vertexCount: positions.length / 3, faceCount: faces.length / 3,
    positions, normals, indices: faces, patchIds, decodeMs: performance.now() - started,
  }, [positions.buffer, normals.buffer, faces.buffer, patchIds.buffer]);
}

// CRC-32 (IEEE, as the bundle's), for the preview's check before the decoder's own.
let crcTable = null;
function crc32(bytes) {
  if (!crcTable) {
    crcTable = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      crcTable[n] = c >>> 0;
    }
  }
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; i++) c = crcTable[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

async function handle(message) {
  const { type, bundle: id } = message;
  if (type === 'init') {
    ready ??= init(message);
    await ready;
    post({ type: 'ready' });
    return;
  }
  await ready;
  if (type === 'preview') {
    try {
      await preview(id, message.bytes, message.crc32);
    } finally {
      post({ type: 'previewed', bundle: id });
    }
    return;
  }
  let b = bundles.get(id);
  if (type === 'open') {
    const bundle = pw.openBundle(message.bytes);
    b = { id, bundle, depth: -1, target: Math.max(0, Math.min(bundle.levels, message.target ?? Infinity)), dirty: false, waiting: false, timer: 0,
          received: new Map(), suppressed: new Set(), failed: new Set(), vertexCount: 0 };
    bundles.set(id, b);
    post({ type: 'opened', bundle: id, index: bundle.index });
    return;
  }
  if (!b) return;  // closed meanwhile
  switch (type) {
    case 'base': {
      const started = performance.now();
      await b.bundle.setBase(message.bytes);
      const levels = b.bundle.levels;
      const counts = Array.from({ length: levels + 1 }, (_, j) => [b.bundle.vertexCount(j), b.bundle.faceCount(j)]);
      post({ type: 'based', bundle: id, ms: performance.now() - started, counts });
      b.dirty = true;
      schedule(b);
      break;
    }
    case 'feed': {
      const { stream, bytes, end } = message;
      if (b.failed.has(stream)) return;
      let kept = b.received.get(stream);
      if (!kept) b.received.set(stream, (kept = { pieces: [], end: false }));
      kept.pieces.push(bytes);
      kept.end ||= end;
      if (b.suppressed.has(stream)) return;
      try {
        if (bytes.length) feedStream(b, stream, bytes);
        if (end) finishStream(b, stream);
      } catch (error) {
        // A damaged stream costs only its own region: drop it and go on without it.
        b.failed.add(stream);
        b.received.delete(stream);
        try { dropStream(b, stream); } catch { /* already unusable */ }
        post({ type: 'streamError', bundle: id, stream, message: error.message });
      }
      b.dirty = true;
      schedule(b);
      break;
    }
    case 'suppress': {
      const next = new Set(message.streams);
      for (const s of next) if (!b.suppressed.has(s) && !b.failed.has(s)) dropStream(b, s);
      for (const s of b.suppressed) {
        if (next.has(s) || b.failed.has(s)) continue;
        const kept = b.received.get(s);
        if (!kept) continue;
        for (const piece of kept.pieces) feedStream(b, s, piece);
        if (kept.end) finishStream(b, s);
      }
      b.suppressed = next;
      b.dirty = true;
      schedule(b);
      break;
    }
    case 'target':
      b.target = Math.max(0, Math.min(b.bundle.levels, message.depth));
      b.dirty = true;
      schedule(b);
      break;
    case 'ack':
      b.waiting = false;
      if (b.dirty) schedule(b);
      break;
    case 'close':
      clearTimeout(b.timer);
      b.bundle.dispose();
      bundles.delete(id);
      break;
    default:
      break;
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
