// Bundles made by the native encoder decode in Node, through the WebAssembly module, to
// exactly the positions the native decoder writes: whole and cut streams, prefixes of the
// file, every depth, and streams fed in pieces of any size.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { loadPatchwave, decodeDracoMesh } from '../../wasm/index.mjs';
import { makeIrregularBox, makeSemiRegular, random, readObj, runTool, tempDir } from './support.mjs';

const dir = tempDir();
let pw;
const meshes = {};
const bundles = {};
const nativeCache = new Map();

function encode(name, mesh, ...args) {
  const path = join(dir, `${name}.pwb`);
  runTool('encode', meshes[mesh], '-o', path, '--segment', 'none', ...args);
  bundles[name] = { path, bytes: new Uint8Array(readFileSync(path)) };
}

// The native decoder's surface (OBJ: doubles exactly).
function nativeDecode(name, ...args) {
  const key = [name, ...args].join(' ');
  if (!nativeCache.has(key)) {
    const out = join(dir, `decoded-${nativeCache.size}.obj`);
    runTool('decode', bundles[name].path, '-o', out, ...args);
    nativeCache.set(key, readObj(out));
  }
  return nativeCache.get(key);
}

// Positions bit-identical to the native doubles, the float32 view their rounding, and
// the same faces.
function assertSameSurface(geometry, native, what) {
  assert.equal(geometry.vertexCount * 3, native.positions.length, `${what}: vertex count`);
  assert.deepEqual(geometry.positions64, native.positions, `${what}: positions (float64)`);
  assert.deepEqual(geometry.positions, Float32Array.from(native.positions), `${what}: positions (float32)`);
  assert.deepEqual(geometry.indices, native.faces, `${what}: faces`);
}

before(async () => {
  meshes.sphere = makeSemiRegular(dir, 'sphere', { shape: 'sphere', levels: 4 });
  meshes.hexagon = makeSemiRegular(dir, 'hexagon', { shape: 'hexagon', levels: 4 });
  encode('sphere', 'sphere');
  encode('sphere-3000', 'sphere', '--bytes', '3000');
  encode('sphere-1200', 'sphere', '--bytes', '1200');
  encode('sphere-linear', 'sphere', '--filter', 'linear', '--bytes', '4000');
  encode('hexagon', 'hexagon');
  // Remeshed with the defaults: creases tagged, predicted by the curve rule.
  meshes.box = makeIrregularBox(dir, 'box');
  // The cut keeps the header, index, base and half the stream of the whole bundle.
  const encodeBox = (name, ...args) => {
    const path = join(dir, `${name}.pwb`);
    const printed = runTool('encode', meshes.box, '-o', path, '--no-exact', ...args);
    bundles[name] = { path, bytes: new Uint8Array(readFileSync(path)) };
    return printed;
  };
  const [, fixed, base, stream] = encodeBox('box').match(/header\+index (\d+), base (\d+), stream (\d+)/).map(Number);
  encodeBox('box-cut', '--bytes', String(fixed + base + Math.floor(stream / 2)));
  pw = await loadPatchwave();
});

test('draco3d decodes the base exactly as the native libdraco does', async () => {
  const draco = await pw.draco();
  for (const name of ['sphere', 'hexagon']) {
    const file = bundles[name].bytes;
    const bundle = pw.openBundle(file);
    const { offset, length } = bundle.baseRange;
    const chunk = file.subarray(offset, offset + length);
    const inner = pw.baseChunkDraco(chunk);
    const draco3dMesh = decodeDracoMesh(draco, chunk.subarray(inner.offset, inner.offset + inner.length));
    const native = nativeDecode(name, '--depth', '0');
    assert.deepEqual(Float64Array.from(draco3dMesh.positions), native.positions, `${name}: base positions`);
    assert.deepEqual(draco3dMesh.faces, native.faces, `${name}: base faces`);
    await bundle.setBase(chunk);
    assertSameSurface(bundle.geometry(0), native, `${name} depth 0`);
    bundle.dispose();
  }
});

test('the index reads as the native tool prints it', () => {
  const info = JSON.parse(runTool('info', '--json', bundles['sphere-3000'].path));
  const bundle = pw.openBundle(bundles['sphere-3000'].bytes);
  const { index } = bundle;
  bundle.dispose();
  assert.equal(index.fileSize, info.file_size);
  assert.equal(index.levels, info.levels);
  assert.equal(index.baseVertices, info.base_vertices);
  assert.equal(index.baseFaces, info.base_faces);
  assert.equal(index.inputVertices, info.input_vertices);
  assert.deepEqual(index.box, { min: info.bbox_min, max: info.bbox_max });
  assert.deepEqual(index.chunks, info.chunks);
  assert.equal(index.patches.length, 1);
  const [patch] = index.patches;
  const [nativePatch] = info.patches;
  assert.equal(patch.complete, false);
  assert.equal(patch.complete, nativePatch.complete);
  assert.equal(patch.step, nativePatch.step);
  assert.equal(patch.normalShift, nativePatch.normal_shift);
  assert.equal(patch.filter, 0);
  assert.deepEqual(patch.box, { min: nativePatch.bbox_min, max: nativePatch.bbox_max });
  assert.deepEqual(patch.truncation, nativePatch.truncation.map((t) => ({ bytes: t.bytes, rmsError: t.rms, maxError: t.max })));
  assert.equal(patch.offset, info.chunks[patch.chunk].offset);
  assert.equal(patch.length, info.chunks[patch.chunk].length);
  assert.equal(patch.truncation.at(-1).bytes, patch.length);
  assert.equal(typeof patch.cone.cos, 'number');
  assert.equal(patch.cone.axis.length, 3);
});

test('whole bundles, encoder cuts and every depth: positions bit-identical to native', async () => {
  for (const name of ['sphere', 'sphere-3000', 'sphere-1200', 'sphere-linear', 'hexagon']) {
    const bundle = await pw.decodeBundle(bundles[name].bytes);
    assertSameSurface(bundle.geometry(), nativeDecode(name), name);
    bundle.dispose();
  }
  const bundle = await pw.decodeBundle(bundles['sphere-3000'].bytes);
  for (let depth = 0; depth <= bundle.levels; depth++) {
    const g = bundle.geometry(depth);
    assert.equal(g.depth, depth);
    assert.equal(g.faceCount, 20 * 4 ** depth);
    assertSameSurface(g, nativeDecode('sphere-3000', '--depth', String(depth)), `depth ${depth}`);
  }
  bundle.dispose();
});

test('creases: a remeshed box decodes bit-identical to native, whole, cut and at every depth', async () => {
  for (const name of ['box', 'box-cut']) {
    const bundle = await pw.decodeBundle(bundles[name].bytes);
    const info = JSON.parse(runTool('info', '--json', bundles[name].path));
    assert.ok(bundle.index.creaseEdges.length >= 12, `${name}: ${bundle.index.creaseEdges.length} crease edges`);
    assert.deepEqual([...bundle.index.creaseEdges], info.crease_edges);
    for (let depth = 0; depth <= bundle.levels; depth++) {
      assertSameSurface(bundle.geometry(depth), nativeDecode(name, '--depth', String(depth)), `${name} depth ${depth}`);
    }
    bundle.dispose();
  }
  // Prefixes: the base alone (every level predicted along the creases) and on.
  const { bytes } = bundles.box;
  const bundle = pw.openBundle(bytes);
  const start = bundle.index.chunks[1].offset;
  bundle.dispose();
  for (const end of [start, start + 200, Math.floor((start + bytes.length) / 2)]) {
    const prefix = await pw.decodeBundle(bytes, { maxBytes: end });
    assertSameSurface(prefix.geometry(), nativeDecode('box', '--bytes', String(end)), `box prefix ${end}`);
    prefix.dispose();
  }
});

// Prefix lengths of the file worth checking: just the base, the stream's header bytes,
// the truncation points of the index, and the last bytes.
function prefixPoints(bytes) {
  const bundle = pw.openBundle(bytes);
  const [patch] = bundle.index.patches;
  bundle.dispose();
  const points = new Set([patch.offset, patch.offset + 1, patch.offset + 3, patch.offset + 4, patch.offset + 5]);
  for (const t of patch.truncation.filter((_, i) => i % 4 === 1)) points.add(patch.offset + t.bytes);
  points.add(patch.offset + Math.floor(patch.length / 2) + 7);
  points.add(bytes.length - 1);
  points.add(bytes.length);
  return [...points].sort((a, b) => a - b);
}

test('prefixes of the file decode as the native decoder decodes them', async () => {
  for (const name of ['sphere', 'sphere-1200']) {
    const { bytes } = bundles[name];
    for (const n of prefixPoints(bytes)) {
      const bundle = await pw.decodeBundle(bytes, { maxBytes: n });
      assertSameSurface(bundle.geometry(), nativeDecode(name, '--prefix', String(n)), `${name}, ${n} bytes`);
      bundle.dispose();
    }
  }
});

test('streams fed in pieces of 1 byte, 1..500 bytes and all at once give the same surfaces', async () => {
  const name = 'sphere';
  const { bytes } = bundles[name];
  const checkpoints = prefixPoints(bytes);
  const expected = new Map(checkpoints.map((n) => [n, nativeDecode(name, '--prefix', String(n))]));
  const rng = random(6);
  const pieceSizes = { '1 byte': () => 1, 'random 1..500': () => 1 + Math.floor(rng() * 500), 'all at once': () => Infinity };
  for (const [label, nextSize] of Object.entries(pieceSizes)) {
    const header = bytes.subarray(0, pw.headerAndIndexSize(bytes.subarray(0, 32)));
    const bundle = pw.openBundle(header);
    const base = bundle.baseRange;
    await bundle.setBase(bytes.slice(base.offset, base.offset + base.length));
    const [patch] = bundle.index.patches;
    const end = patch.offset + patch.length;
    let at = patch.offset;
    const stops = checkpoints.filter((n) => n >= at && n < end);
    while (at < end) {
      if (stops.length && stops[0] === at) {
        assertSameSurface(bundle.geometry(), expected.get(stops.shift()), `${label}, at byte ${at}`);
      }
      const limit = stops.length ? stops[0] : end;
      const next = Math.min(limit, at + nextSize(), end);
      bundle.feedStream(0, bytes.slice(at, next));  // a copy: the module must not keep a view on it
      at = next;
      // An unasked-for synthesis midway must not disturb the decoder.
      if (rng() < 0.002) bundle.geometry(Math.floor(rng() * 3));
    }
    assert.equal(bundle.streamBytesReceived(0), patch.length);
    assert.equal(bundle.streamFinished(0), false);
    bundle.finishStream(0);
    assert.equal(bundle.streamFinished(0), true);
    assertSameSurface(bundle.geometry(), expected.get(bytes.length), `${label}, whole stream`);
    bundle.dispose();
  }
});

test('normals are unit area-weighted vertex normals; one patch gives patch ids 0', async () => {
  const bundle = await pw.decodeBundle(bundles.sphere.bytes);
  const g = bundle.geometry();
  const p = g.positions64.slice();
  const { normals, indices, patchIds } = g;
  assert.ok(normals instanceof Float32Array && patchIds instanceof Uint16Array && indices instanceof Uint32Array);
  assert.equal(normals.length, p.length);
  assert.equal(patchIds.length, g.vertexCount);
  assert.ok(patchIds.every((id) => id === 0));
  const sum = new Float64Array(p.length);
  for (let f = 0; f < indices.length; f += 3) {
    const [a, b, c] = [indices[f] * 3, indices[f + 1] * 3, indices[f + 2] * 3];
    const u = [p[b] - p[a], p[b + 1] - p[a + 1], p[b + 2] - p[a + 2]];
    const v = [p[c] - p[a], p[c + 1] - p[a + 1], p[c + 2] - p[a + 2]];
    const n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    for (const i of [a, b, c]) for (let k = 0; k < 3; k++) sum[i + k] += n[k];
  }
  let outward = 0;
  for (let i = 0; i < p.length; i += 3) {
    const length = Math.hypot(sum[i], sum[i + 1], sum[i + 2]);
    for (let k = 0; k < 3; k++) assert.ok(Math.abs(normals[i + k] - sum[i + k] / length) < 1e-6);
    if (normals[i] * p[i] + normals[i + 1] * p[i + 1] + normals[i + 2] * p[i + 2] > 0) outward++;
  }
  assert.equal(outward, g.vertexCount, 'a sphere wound counter-clockwise has outward normals');
  bundle.dispose();
});
