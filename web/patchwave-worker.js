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
  const [api, wasmBinary] = await Promise.all([
    import(new URL('index.mjs', wasmPath).href),
    fetchBytes(new URL('dist/patchwave.wasm', wasmPath).href),
  ]);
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

// Midpoint prolongation of level-`from` values (3 a vertex) to level `to`: the surface
// the coarser level shows, sampled at the finer level's vertices (nested numbering: the
// odd vertex of edge e of level j is vertex V_j + e of level j + 1).
function prolong(b, values, from, to, normalise) {
  let v = values;
  for (let j = from; j < to; j++) {
    const edges = b.edges[j];
    const vj = v.length / 3;
    const next = new Float32Array((vj + edges.length / 2) * 3);
    next.set(v);
    for (let e = 0, o = vj * 3; e < edges.length; e += 2, o += 3) {
      const a = edges[e] * 3, c = edges[e + 1] * 3;
      let x = (v[a] + v[c]) * 0.5, y = (v[a + 1] + v[c + 1]) * 0.5, z = (v[a + 2] + v[c + 2]) * 0.5;
      if (normalise) {
        const n = Math.hypot(x, y, z) || 1;
        x /= n; y /= n; z /= n;
      }
      next[o] = x; next[o + 1] = y; next[o + 2] = z;
    }
    v = next;
  }
  return v;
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
      message.parentEdges = b.edges[b.depth].slice();
      transfer.push(message.parentEdges.buffer);
    } else if (b.depth >= 0 && b.last) {
      message.morphPositions = prolong(b, b.last.positions, b.depth, depth, false);
      message.morphNormals = prolong(b, b.last.normals, b.depth, depth, true);
      transfer.push(message.morphPositions.buffer, message.morphNormals.buffer);
    }
  }
  // Keep what the page shows, for the next level's morph start (copies: the sent ones move).
  b.last = { positions: positions.slice(), normals: normals.slice() };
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

function baseFaces(b) {
  const g = b.bundle.geometry(0);
  return { vertexCount: g.vertexCount, faces: g.indices.slice() };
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
  let b = bundles.get(id);
  if (type === 'open') {
    const bundle = pw.openBundle(message.bytes);
    b = { id, bundle, depth: -1, target: Math.max(0, Math.min(bundle.levels, message.target ?? Infinity)), dirty: false, waiting: false, timer: 0,
          received: new Map(), suppressed: new Set(), failed: new Set(), edges: [], last: null };
    bundles.set(id, b);
    post({ type: 'opened', bundle: id, index: bundle.index });
    return;
  }
  if (!b) return;  // closed meanwhile
  switch (type) {
    case 'base': {
      const started = performance.now();
      await b.bundle.setBase(message.bytes);
      // The edges of each level, for morphing between levels.
      const { vertexCount, faces } = baseFaces(b);
      const hierarchy = pw.buildHierarchy(vertexCount, faces, b.bundle.levels);
      try {
        for (let j = 0; j < b.bundle.levels; j++) b.edges.push(hierarchy.edges(j).slice());
      } finally {
        hierarchy.dispose();
      }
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
