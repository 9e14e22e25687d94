// Patches and seams through the WebAssembly module: every stream fed, one patch with its
// seams only, per-patch depths and byte budgets in the encoder's order all give exactly
// the native decoder's surface; a patch decoded alone is bit-identical to the same patch
// decoded with everything; mixed depths are crack-free.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { loadPatchwave } from '../../wasm/index.mjs';
import { makeSemiRegular, random, readObj, runTool, tempDir } from './support.mjs';

const dir = tempDir();
let pw;
let path;
let file;

function nativeDecode(...args) {
  const out = join(dir, `decoded-${args.join('_').replace(/[^\w]/g, '')}.obj`);
  runTool('decode', path, '-o', out, ...args);
  return readObj(out);
}

function assertSameSurface(geometry, native, what) {
  assert.equal(geometry.vertexCount * 3, native.positions.length, `${what}: vertex count`);
  assert.deepEqual(geometry.positions64, native.positions, `${what}: positions (float64)`);
  assert.deepEqual(geometry.indices, native.faces, `${what}: faces`);
}

async function opened() {
  const bundle = pw.openBundle(file);
  const { offset, length } = bundle.baseRange;
  await bundle.setBase(file.subarray(offset, offset + length));
  return bundle;
}

// Feeds stream s up to `bytes` bytes in random pieces (finishing a whole stream).
function feed(bundle, s, bytes, rng) {
  const record = bundle.stream(s);
  const end = Math.min(bytes ?? record.length, record.length);
  for (let at = 0; at < end;) {
    const next = Math.min(end, at + 1 + Math.floor(rng() * 97));
    bundle.feedStream(s, file.slice(record.offset + at, record.offset + next));
    at = next;
  }
  if (end === record.length) bundle.finishStream(s);
}

// Every directed edge once and its reverse once: closed, no T-junctions.
function openEdges(indices) {
  const directed = new Map();
  for (let i = 0; i < indices.length; i += 3)
    for (let k = 0; k < 3; k++) {
      const key = `${indices[i + k]},${indices[i + ((k + 1) % 3)]}`;
      directed.set(key, (directed.get(key) ?? 0) + 1);
    }
  let bad = 0;
  for (const [key, n] of directed) {
    const [a, b] = key.split(',');
    bad += n !== 1 || !directed.has(`${b},${a}`);
  }
  return bad;
}

before(async () => {
  const mesh = makeSemiRegular(dir, 'sphere', { shape: 'sphere', levels: 4 });
  path = join(dir, 'sphere.pwb');
  runTool('encode', mesh, '-o', path, '--segment', 'rule1', '--min-patch-faces', '2');  // several patches, small as it is
  file = new Uint8Array(readFileSync(path));
  pw = await loadPatchwave();
});

test('the index lists patches, seams, the partition and the fetch order', () => {
  const info = JSON.parse(runTool('info', '--json', path));
  const bundle = pw.openBundle(file);
  const { index } = bundle;
  assert.ok(bundle.patchCount >= 2, 'the sphere segments into several patches');
  assert.equal(bundle.patchCount, info.patches.length);
  assert.equal(bundle.seamCount, info.seams.length);
  assert.ok(bundle.seamCount >= 1);
  assert.equal(index.patchOfBaseFace.length, index.baseFaces);
  for (const seam of index.seams) {
    assert.equal(seam.kind, 'seam');
    assert.ok(seam.patches[0] < seam.patches[1] && seam.patches[1] < bundle.patchCount);
  }
  assert.deepEqual(index.fetchOrder.map((s) => [s.stream, s.bytes]), info.fetch_order);
  for (const step of index.fetchOrder) assert.ok(step.bytes <= bundle.stream(step.stream).length);
  bundle.dispose();
});

test('every stream fed: the native surface, bit for bit', async () => {
  const bundle = await opened();
  const rng = random(3);
  for (let s = 0; s < bundle.streamCount; s++) feed(bundle, s, undefined, rng);
  assertSameSurface(bundle.geometry(), nativeDecode(), 'all streams');
  bundle.dispose();
  const whole = await pw.decodeBundle(file);
  assert.deepEqual(whole.damaged, []);
  assertSameSurface(whole.geometry(), nativeDecode(), 'decodeBundle');
  whole.dispose();
});

test('a patch with its seams alone: native ROI decoding, and bit-identical to everything', async () => {
  const all = await pw.decodeBundle(file);
  const full = all.geometry().positions64.slice();
  all.dispose();
  const probe = await opened();
  const levels = probe.levels;
  for (let p = 0; p < probe.patchCount; p++) {
    const bundle = await opened();
    const rng = random(10 + p);
    const needed = bundle.streamsOfPatch(p);
    assert.equal(needed[0], p);
    for (const s of needed) feed(bundle, s, undefined, rng);
    // Others unfed: the subdivision surface there, as `--others subdiv`.
    const g = bundle.geometry();
    assertSameSurface(g, nativeDecode('--roi', String(p), '--others', 'subdiv'), `patch ${p} alone`);
    let differ = 0;
    for (let v = 0; v < g.vertexCount; v++)
      if (g.patchIds[v] === p)
        for (let c = 0; c < 3; c++) differ += g.positions64[3 * v + c] !== full[3 * v + c];
    assert.equal(differ, 0, `patch ${p}: positions differ from the full decode`);
    // Others at the base: stitched, as `--others base`.
    const depths = Array.from({ length: bundle.patchCount }, (_, q) => (q === p ? -1 : 0));
    const mixed = bundle.geometryPatches(depths);
    assertSameSurface(mixed, nativeDecode('--roi', String(p), '--others', 'base'), `patch ${p}, others base`);
    assert.equal(openEdges(mixed.indices), 0, `patch ${p}, others base: cracks`);
    bundle.dispose();
  }
  // Any mix of depths is closed.
  const bundle = await opened();
  for (let s = 0; s < bundle.streamCount; s++) feed(bundle, s, undefined, random(1));
  for (let k = 0; k <= levels; k++) {
    const depths = Array.from({ length: bundle.patchCount }, (_, q) => (q + k) % (levels + 1));
    assert.equal(openEdges(bundle.geometryPatches(depths).indices), 0, `depths ${depths}`);
  }
  bundle.dispose();
  probe.dispose();
});

test('byte budgets in the fetch order: the native --bytes surface', async () => {
  const probe = pw.openBundle(file);
  const fixed = probe.baseRange.offset + probe.baseRange.length;
  probe.dispose();
  for (const extra of [0, 100, 700, 2000, file.length]) {
    const bytes = fixed + extra;
    const bundle = await opened();
    const grant = bundle.fetchGrants(extra);
    assert.deepEqual(pw.fetchGrants(bundle.index, extra), grant);
    const rng = random(extra);
    grant.forEach((n, s) => { if (n > 0) feed(bundle, s, n, rng); });
    assertSameSurface(bundle.geometry(), nativeDecode('--bytes', String(bytes)), `${bytes} bytes`);
    bundle.dispose();
  }
});

test('stream numbers are checked', async () => {
  const bundle = await opened();
  assert.throws(() => bundle.feedStream(bundle.streamCount, new Uint8Array(1)), /no stream/);
  assert.throws(() => bundle.stream(-1), /no stream -1/);
  assert.throws(() => bundle.streamsOfPatch(bundle.patchCount), /no patch/);
  const seam = bundle.patchCount;
  const record = bundle.stream(seam);
  bundle.feedStream(seam, file.subarray(record.offset, record.offset + record.length - 1));
  assert.throws(() => bundle.finishStream(seam), /seam 0: \d+ of \d+ bytes received/);
  bundle.dropStream(seam);
  assert.equal(bundle.streamBytesReceived(seam), 0);
  bundle.dispose();
});
