// The Patchwave decoding worker. It holds the WebAssembly module, the only reader of the
// bundle format: the page asks it what the first bytes of a file tell, and hands it the
// bytes of the header and index, the base chunk and the streams. It sends surfaces ready
// to draw: positions and normals (computed in C++), faces with a depth per patch
// (stitched without cracks by the decoder), the patch of each vertex, and where each
// vertex starts its geomorph on the surface shown before; and, when the page asks, the
// exact tail's mesh (the input through Draco, decoded by the Draco that decodes the
// base) in place of them. One worker serves several bundles; each lives in its own
// decoder. The messages are listed in decoder-channel.js.
//
// The worker is made from this module's functions (as three.js's DRACOLoader makes its
// own): workerSource() is their text, run as a classic worker from a Blob, so that no
// bundler or host has to find a worker file, and Draco's classic decoder script loads
// with importScripts. Its state lives on `self` (names a minifier keeps).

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
      import(new URL('dist/index.mjs', wasmPath).href),  // the minified copy of index.mjs
      fetchBytes(new URL('dist/patchwave.wasm', wasmPath).href),
    ]);
    self.api = module;
    self.pw = await module.loadPatchwave({ wasmBinary, draco });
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
    this.target = Math.max(0, Math.min(bundle.levels, target ?? Infinity));  // the finest depth shown
    this.pending = null;        // patches still waiting for wanted data (null: all of them)
    this.seq = 0;               // messages that may change the surface, taken so far
    this.dirty = false;         // the surface changed since the last geometry sent
    this.waiting = false;       // the page has not acknowledged the last geometry yet
    this.timer = 0;
    this.received = new Map();  // stream -> {pieces, end}: what came, to feed again after suppress
    this.suppressed = new Set();
    this.failed = new Set();
    this.parents = null;        // vertexParents(), once the base is set
    this.shown = null;          // the last surface sent: {positions, normals, used, nested}
    this.capacity = null;       // {vertices, faces} of the page's buffers (surfaceCapacity)
    this.exact = null;          // the exact mesh (decodeExact), the surface while it is set
    this.exactSent = false;     // ... and it was sent: the changes taken since wait for progressive
    this.exactMs = 0;           // its decoding time
  }

  feed(stream, pieces, end) {
    for (const piece of pieces) if (piece.length) this.bundle.feedStream(stream, piece);
    if (end) this.bundle.finishStream(stream);
  }

  // The depth of each patch: the finest for patches that wait for nothing the view wants
  // (what they have is all they will get); for the others, as deep as their decoded
  // details reach. Before the page has said which wait (the first frame), all do.
  depths() {
    const data = this.bundle.patchDetailDepths();
    const finest = this.bundle.levels;
    return Array.from(data, (d, p) => Math.min(this.target, !this.pending || this.pending.has(p) ? d : finest));
  }
}

// Where each vertex of a new surface starts its geomorph: a vertex shown before where it
// was; a new one at the middle of its parent edge on that surface (parents come first in
// the nested numbering); a centre vertex of a stitching fan at the mean of its fan.
function morphStart(shown, parents, base, nested, g) {
  const p = g.positions, n = g.normals;
  const p0 = new Float32Array(p.length), n0 = new Float32Array(n.length);
  if (!shown) {
    p0.set(p);
    n0.set(n);
    return { p0, n0 };
  }
  for (let v = 0; v < nested; v++) {
    const k = 3 * v;
    if (v < shown.nested && shown.used[v]) {
      for (let c = 0; c < 3; c++) { p0[k + c] = shown.positions[k + c]; n0[k + c] = shown.normals[k + c]; }
    } else if (v < base) {
      for (let c = 0; c < 3; c++) { p0[k + c] = p[k + c]; n0[k + c] = n[k + c]; }
    } else {
      const a = 3 * parents[2 * (v - base)], b = 3 * parents[2 * (v - base) + 1];
      for (let c = 0; c < 3; c++) { p0[k + c] = (p0[a + c] + p0[b + c]) / 2; n0[k + c] = n0[a + c] + n0[b + c]; }
      const l = Math.hypot(n0[k], n0[k + 1], n0[k + 2]) || 1;
      for (let c = 0; c < 3; c++) n0[k + c] /= l;
    }
  }
  fanCentres(g.indices, nested, p0, n0);
  return { p0, n0 };
}

// Centre vertices (numbered from `nested` on) start at the mean of the vertices they fan to.
function fanCentres(indices, nested, p0, n0) {
  const count = p0.length / 3 - nested;
  if (count <= 0) return;
  const sums = new Float64Array(count * 7);
  for (let f = 0; f < indices.length; f += 3) {
    for (let k = 0; k < 3; k++) {
      const c = indices[f + k] - nested;
      if (c < 0) continue;
      for (const o of [indices[f + ((k + 1) % 3)], indices[f + ((k + 2) % 3)]]) {
        if (o >= nested) continue;
        for (let i = 0; i < 3; i++) { sums[7 * c + i] += p0[3 * o + i]; sums[7 * c + 3 + i] += n0[3 * o + i]; }
        sums[7 * c + 6]++;
      }
    }
  }
  for (let c = 0; c < count; c++) {
    const w = sums[7 * c + 6] || 1, k = 3 * (nested + c);
    const l = Math.hypot(sums[7 * c + 3], sums[7 * c + 4], sums[7 * c + 5]) || 1;
    for (let i = 0; i < 3; i++) { p0[k + i] = sums[7 * c + i] / w; n0[k + i] = sums[7 * c + 3 + i] / l; }
  }
}

// The vertices a surface's faces use (of the nested ones).
function usedVertices(indices, nested) {
  const used = new Uint8Array(nested);
  for (let i = 0; i < indices.length; i++) if (indices[i] < nested) used[indices[i]] = 1;
  return used;
}

function sendGeometry(b) {
  if (!b.dirty || b.waiting || !b.bundle.hasBase) return;
  if (b.exact) {
    if (!b.exactSent) sendExact(b);
    return;
  }
  const started = performance.now();
  const seq = b.seq;
  const depths = b.depths();
  const g = b.bundle.geometryPatches(depths);
  const surface = {
    positions: g.positions.slice(), normals: g.normals.slice(), indices: g.indices.slice(), patchIds: g.patchIds.slice(),
  };
  const deepest = Math.max(0, ...depths);
  const base = b.bundle.vertexCount(0), nested = b.bundle.vertexCount(deepest);
  b.parents ??= b.bundle.vertexParents();
  const { p0, n0 } = morphStart(b.shown, b.parents, base, nested, surface);
  b.shown = {
    positions: surface.positions, normals: surface.normals, used: usedVertices(surface.indices, nested), nested,
    indices: surface.indices, patchIds: surface.patchIds,
  };
  const capacity = surfaceCapacity(b, g.vertexCount, g.faceCount);
  const message = {
    type: 'geometry', bundle: b.id, seq, depth: deepest, depths, nested, vertexCount: g.vertexCount, faceCount: g.faceCount,
    capacity, decodeMs: 0, ...padded(surface, p0, n0, capacity),
  };
  b.dirty = false;
  b.waiting = true;
  message.decodeMs = performance.now() - started;
  post(message, transfers(message));
}

// The exact mesh as a surface: the input's connectivity, buffers of its own size, no
// patches (every id 0), no morph (its start is its end: nothing on screen shares its
// vertices). The next streams' surface starts from nothing either (b.shown).
function sendExact(b) {
  const g = b.exact;
  const capacity = { vertices: g.vertexCount, faces: g.faceCount };
  const surface = { positions: g.positions, normals: g.normals, indices: g.indices, patchIds: new Uint16Array(g.vertexCount) };
  const message = {
    type: 'geometry', bundle: b.id, seq: b.seq, exact: true, depth: b.bundle.levels, vertexCount: g.vertexCount,
    faceCount: g.faceCount, capacity, decodeMs: b.exactMs, ...padded(surface, g.positions, g.normals, capacity),
  };
  b.exactSent = true;
  b.shown = null;
  b.dirty = false;
  b.waiting = true;
  post(message, transfers(message));
}

// The buffers' size, vertices and faces: the finest level shown and a quarter more
// (stitching fans add vertices), larger when a surface needs it. The page's buffers are
// the arrays sent, this long: it draws them without copying.
function surfaceCapacity(b, vertices, faces) {
  const top = Math.min(b.target, b.bundle.levels);
  const c = b.capacity ?? { vertices: Math.ceil(b.bundle.vertexCount(top) * 1.25), faces: Math.ceil(b.bundle.faceCount(top) * 1.25) };
  if (vertices > c.vertices || faces > c.faces) {
    b.capacity = { vertices: Math.ceil(Math.max(vertices, c.vertices) * 1.25), faces: Math.ceil(Math.max(faces, c.faces) * 1.25) };
  } else {
    b.capacity = c;
  }
  return b.capacity;
}

// A surface's arrays at the buffers' size (the worker keeps its own for the next morph).
function padded(surface, p0, n0, capacity) {
  const at = (Type, values, length) => {
    const out = new Type(length);
    out.set(values);
    return out;
  };
  const v = capacity.vertices;
  return {
    positions: at(Float32Array, surface.positions, 3 * v), normals: at(Float32Array, surface.normals, 3 * v),
    positions0: at(Float32Array, p0, 3 * v), normals0: at(Float32Array, n0, 3 * v),
    indices: at(Uint32Array, surface.indices, 3 * capacity.faces), patchIds: at(Uint16Array, surface.patchIds, v),
  };
}

function transfers(m) {
  return [m.positions.buffer, m.normals.buffer, m.positions0.buffer, m.normals0.buffer, m.indices.buffer, m.patchIds.buffer];
}

// The patches of the surface shown of which a view sees no pixel: the surface drawn with
// a depth test into a small buffer (width x height, the clip matrix `m` of the view,
// column-major, model to clip), each pixel keeping the patch of the nearest face.
// Faces reaching behind the eye count as seen. Both sides are drawn, as on screen.
function hiddenPatches(shown, m, width, height, patchCount) {
  const { positions: p, indices, patchIds } = shown;
  const n = p.length / 3;
  const sx = new Float32Array(n), sy = new Float32Array(n), sz = new Float32Array(n), behind = new Uint8Array(n);
  for (let v = 0; v < n; v++) {
    const x = p[3 * v], y = p[3 * v + 1], z = p[3 * v + 2];
    const w = m[3] * x + m[7] * y + m[11] * z + m[15];
    if (!(w > 1e-9)) { behind[v] = 1; continue; }
    sx[v] = ((m[0] * x + m[4] * y + m[8] * z + m[12]) / w + 1) * 0.5 * width;
    sy[v] = ((m[1] * x + m[5] * y + m[9] * z + m[13]) / w + 1) * 0.5 * height;
    sz[v] = (m[2] * x + m[6] * y + m[10] * z + m[14]) / w;
  }
  const depth = new Float32Array(width * height).fill(Infinity), owner = new Int32Array(width * height).fill(-1);
  const seen = new Uint8Array(patchCount);
  for (let f = 0; f < indices.length; f += 3) {
    const a = indices[f], b = indices[f + 1], c = indices[f + 2];
    if (behind[a] || behind[b] || behind[c]) { seen[patchIds[a]] = 1; continue; }
    rasterise(sx, sy, sz, a, b, c, width, height, depth, owner, patchIds[a]);
  }
  for (let i = 0; i < owner.length; i++) if (owner[i] >= 0) seen[owner[i]] = 1;
  const hidden = [];
  for (let k = 0; k < patchCount; k++) if (!seen[k]) hidden.push(k);
  return hidden;
}

// One triangle into the depth buffer: the pixel centres it covers, nearer than held.
function rasterise(sx, sy, sz, a, b, c, width, height, depth, owner, patch) {
  const x0 = Math.max(0, Math.floor(Math.min(sx[a], sx[b], sx[c]))), x1 = Math.min(width - 1, Math.ceil(Math.max(sx[a], sx[b], sx[c])));
  const y0 = Math.max(0, Math.floor(Math.min(sy[a], sy[b], sy[c]))), y1 = Math.min(height - 1, Math.ceil(Math.max(sy[a], sy[b], sy[c])));
  const area = (sx[b] - sx[a]) * (sy[c] - sy[a]) - (sx[c] - sx[a]) * (sy[b] - sy[a]);
  if (x0 > x1 || y0 > y1 || area === 0) return;
  for (let y = y0; y <= y1; y++) {
    const py = y + 0.5;
    for (let x = x0; x <= x1; x++) {
      const px = x + 0.5;
      const wa = ((sx[b] - px) * (sy[c] - py) - (sx[c] - px) * (sy[b] - py)) / area;
      const wb = ((sx[c] - px) * (sy[a] - py) - (sx[a] - px) * (sy[c] - py)) / area;
      const wc = 1 - wa - wb;
      if (wa < 0 || wb < 0 || wc < 0) continue;
      const z = wa * sz[a] + wb * sz[b] + wc * sz[c];
      const i = y * width + x;
      if (z < depth[i]) { depth[i] = z; owner[i] = patch; }
    }
  }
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

function boxOf(positions) {
  const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) for (let k = 0; k < 3; k++) {
    min[k] = Math.min(min[k], positions[i + k]);
    max[k] = Math.max(max[k], positions[i + k]);
  }
  return { min, max };
}

// The base chunk before the index is open: Draco's mesh is the depth-0 surface (the same
// vertices and faces the decoder builds from it), drawn at once. Unchecked data is not
// shown: the chunk's CRC (the index's, read early) and Draco's own checks must pass.
async function preview(id, bytes, crc) {
  const started = performance.now();
  if (self.pw.crc32(bytes) !== crc) return null;
  let inner;
  try {
    inner = self.pw.baseChunkDraco(bytes);
  } catch {
    return null;  // not a base chunk after all: the index will say what is wrong
  }
  const { positions, faces } = self.api.decodeDracoMesh(await self.pw.draco(), bytes.subarray(inner.offset, inner.offset + inner.length));
  const normals = self.api.vertexNormals(positions, faces);
  const vertexCount = positions.length / 3;
  const shown = { positions, normals, used: new Uint8Array(vertexCount).fill(1), nested: vertexCount };
  const capacity = { vertices: vertexCount, faces: faces.length / 3 };
  const message = {
    type: 'geometry', bundle: id, preview: true, depth: 0, nested: vertexCount, vertexCount, faceCount: faces.length / 3,
    capacity, box: boxOf(positions), decodeMs: performance.now() - started,
    ...padded({ positions, normals, indices: faces, patchIds: new Uint16Array(vertexCount) }, positions, normals, capacity),
  };
  post(message, transfers(message));
  return shown;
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
}

// The exact tail's chunk (FORMAT.md): checked by the module (length, CRC) and decoded by
// Draco; its mesh is the surface from now on (sendGeometry), until 'progressive'. A
// damaged tail costs only the tail: the page is told, and the streams' surface stays.
async function exact(b, { bytes }) {
  const started = performance.now();
  try {
    b.exact = await b.bundle.decodeExact(bytes);
    b.exactSent = false;
    b.exactMs = performance.now() - started;
  } catch (error) {
    post({ type: 'exactError', bundle: b.id, message: error.message });
  }
}

async function setBase(b, { bytes }) {
  const started = performance.now();
  await b.bundle.setBase(bytes);
  const counts = Array.from({ length: b.bundle.levels + 1 }, (_, j) => [b.bundle.vertexCount(j), b.bundle.faceCount(j)]);
  // The preview, if one was drawn, is what the first surface morphs from.
  b.shown = self.previews?.get(b.id) ?? null;
  self.previews?.delete(b.id);
  post({ type: 'based', bundle: b.id, ms: performance.now() - started, counts });
}

// Messages about one open bundle; all but ack and close may change the surface.
const onBundle = {
  base: setBase,
  feed,
  suppress,
  exact,
  // Back to the streams' surface after the exact mesh.
  progressive(b) {
    b.exact = null;
    b.exactSent = false;
  },
  target(b, { depth }) { b.target = Math.max(0, Math.min(b.bundle.levels, depth)); },
  // The patches still waiting for data the view wants (the others are drawn at the finest depth).
  pending(b, { patches }) { b.pending = new Set(patches); },
  // Which patches a view hides, on the surface last sent.
  visibility(b, { matrix, width, height, key }) {
    if (!b.shown?.indices) return;
    post({ type: 'visible', bundle: b.id, key, hidden: hiddenPatches(b.shown, matrix, width, height, b.bundle.patchCount) });
  },
  ack(b) {
    b.waiting = false;
    if (b.dirty) schedule(b);
  },
  close(b) {
    clearTimeout(b.timer);
    b.bundle.dispose();
    self.bundles.delete(b.id);
  },
};

// The first surface goes out as soon as the base is set, before any stream's bytes: the
// first frame is the base's faces.
async function handleBundle(b, message) {
  const change = !['ack', 'close', 'visibility'].includes(message.type);
  await onBundle[message.type]?.(b, message);
  if (!change || !self.bundles.has(b.id)) return;
  b.seq = message.seq ?? b.seq;
  if (message.type === 'base' && !b.waiting) {
    b.dirty = true;
    sendGeometry(b);
  } else {
    schedule(b);
  }
}

async function handle(message) {
  const { type, bundle: id } = message;
  if (type === 'init') {
    self.moduleReady ??= init(message);
    return self.moduleReady;
  }
  await self.moduleReady;
  if (type === 'probe') {
    try {
      post({ type: 'probed', bundle: id, prefix: self.pw.bundlePrefix(message.bytes) });
    } catch (error) {
      post({ type: 'probed', bundle: id, error: error.message });
    }
  } else if (type === 'preview') {
    try {
      const shown = await preview(id, message.bytes, message.crc32);
      if (shown) (self.previews ??= new Map()).set(id, shown);
    } finally {
      post({ type: 'previewed', bundle: id });
    }
  } else if (type === 'open') {
    const bundle = self.pw.openBundle(message.bytes);
    self.bundles.set(id, new Decoding(id, bundle, message.target));
    post({ type: 'opened', bundle: id, index: bundle.index, baseRange: bundle.baseRange });
  } else if (self.bundles.has(id)) {
    await handleBundle(self.bundles.get(id), message);  // (a bundle closed meanwhile: nothing)
  }
}

// Messages are handled one after another, in order (the base before the first feed).
function main() {
  self.bundles = new Map();
  let queue = Promise.resolve();
  self.onmessage = (event) => {
    const message = event.data;
    queue = queue.then(() => handle(message)).catch((error) => {
      post({ type: 'error', bundle: message.bundle, stage: message.type, message: error.message });
    });
  };
}

const PARTS = [post, loadDraco, init, fetchBytes, Decoding, morphStart, fanCentres, usedVertices, sendGeometry, sendExact,
  surfaceCapacity, padded, transfers, hiddenPatches, rasterise, schedule,
  boxOf, preview, feed, suppress, exact, setBase, handleBundle, handle, main];

// The worker's script: its functions, the message table, and a call of main().
export function workerSource() {
  const table = `const onBundle = {\n${Object.entries(onBundle).map(([k, f]) => `  ${k}: ${methodSource(k, f)},`).join('\n')}\n};`;
  // Each as a constant of its own name (a bundler may have made a class an expression).
  const parts = PARTS.map((f) => `const ${f.name} = ${String(f)};`);
  return `'use strict';\n${parts.join('\n\n')}\n\n${table}\n\n${main.name}();\n`;
}

// A method's text as a property value ("target(b) {...}" becomes "function (b) {...}").
function methodSource(key, f) {
  const s = String(f);
  return s.startsWith(`${key}(`) ? `function ${s.slice(key.length)}` : s;
}
