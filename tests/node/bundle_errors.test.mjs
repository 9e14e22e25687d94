// Damaged, truncated and forged bundles and misuse of the API raise Errors carrying the
// decoder's message, and the module keeps working after them; a hundred
// open/decode/dispose cycles leave its memory as it was.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { loadPatchwave } from '../../wasm/index.mjs';
import { fixChecksums, makeSemiRegular, random, runTool, tempDir } from './support.mjs';

const dir = tempDir();
let pw;
let file;       // a whole stream
let cutFile;    // a stream cut by rate control
let layout;     // byte ranges of the header + index, base and stream

before(async () => {
  const mesh = makeSemiRegular(dir, 'sphere', { shape: 'sphere', levels: 3 });
  runTool('encode', mesh, '-o', join(dir, 'sphere.pwb'), '--segment', 'none');
  runTool('encode', mesh, '-o', join(dir, 'cut.pwb'), '--segment', 'none', '--bytes', '900');
  file = new Uint8Array(readFileSync(join(dir, 'sphere.pwb')));
  cutFile = new Uint8Array(readFileSync(join(dir, 'cut.pwb')));
  pw = await loadPatchwave();
  const bundle = pw.openBundle(file);
  const [base, stream] = bundle.index.chunks;
  layout = { index: [32, base.offset], base: [base.offset, base.offset + base.length],
             stream: [stream.offset, stream.offset + stream.length] };
  bundle.dispose();
});

const flip = (bytes, at, bit = 0) => {
  const copy = bytes.slice();
  copy[at] ^= 1 << bit;
  return copy;
};

// Decodes a whole file; returns the Error it raised, or null.
async function decodeError(bytes) {
  try {
    const bundle = await pw.decodeBundle(bytes);
    bundle.geometry();
    bundle.dispose();
    return null;
  } catch (error) {
    return error;
  }
}

// The module still decodes a good bundle, to the same surface as before.
let reference;
async function assertAlive() {
  const bundle = await pw.decodeBundle(file);
  const positions = bundle.geometry().positions64.slice();
  bundle.dispose();
  reference ??= positions;
  assert.deepEqual(positions, reference);
}

test('header and index: short, damaged at every byte, or truncated', async () => {
  await assertAlive();
  assert.throws(() => pw.headerAndIndexSize(file.subarray(0, 31)), /patchwave: .*32/);
  assert.throws(() => pw.headerAndIndexSize(new Uint8Array(32)), /^Error: patchwave: /);
  assert.equal(pw.headerAndIndexSize(file.subarray(0, 32)), layout.index[1]);
  const [, end] = layout.index;
  for (let at = 0; at < end; at++) {
    const damaged = flip(file, at, at % 8);
    assert.throws(() => pw.openBundle(damaged.subarray(0, end)), /patchwave: (bundle (header|index|version)|not a Patchwave bundle)/, `byte ${at}`);
  }
  for (const n of [0, 1, 20, 32, 33, end - 1]) {
    assert.throws(() => pw.openBundle(file.subarray(0, n)), /^Error: patchwave: /, `${n} bytes`);
    const error = await decodeError(file.subarray(0, n));
    assert.match(error?.message ?? '', /patchwave: .*(bytes|header)/, `${n} bytes`);
  }
  await assertAlive();
});

test('base chunk: damaged, truncated, forged with valid checksums, or missing', async () => {
  const [from, to] = layout.base;
  for (let at = from; at < to; at++)
    assert.match((await decodeError(flip(file, at, at % 8)))?.message ?? '', /base chunk: CRC mismatch/, `byte ${at}`);
  const bundle = pw.openBundle(file);
  await assert.rejects(bundle.setBase(file.subarray(from, to - 1)), /base chunk: .* bytes, the index says/);
  assert.throws(() => bundle.geometry(), /no base mesh yet/);
  assert.throws(() => bundle.feedStream(0, file.subarray(...layout.stream)), /base mesh must come before/);
  bundle.dispose();
  // With the checksums forged, Draco and the hierarchy see the damage: an error, or a
  // surface (a changed coordinate is still a mesh), never a crash.
  const rng = random(11);
  let errors = 0;
  for (let k = 0; k < 60; k++) {
    const at = from + 8 + Math.floor(rng() * (to - from - 8));
    const error = await decodeError(fixChecksums(flip(file, at, Math.floor(rng() * 8))));
    if (error) {
      errors++;
      assert.match(error.message, /^patchwave: /);
    }
  }
  assert.ok(errors > 0, 'some forged base chunks must be refused');
  await assertAlive();
});

test('stream: damaged, truncated, over-fed, or forged with valid checksums', async () => {
  const [from, to] = layout.stream;
  const rng = random(5);
  // A damaged stream costs only its patch: the surface comes back without its details.
  const baseOnly = await pw.decodeBundle(file, { maxBytes: from });
  const expected = baseOnly.geometry().positions64.slice();
  baseOnly.dispose();
  for (let k = 0; k < 40; k++) {
    const at = from + Math.floor(rng() * (to - from));
    const damaged = await pw.decodeBundle(flip(file, at, k % 8));
    assert.equal(damaged.damaged.length, 1, `byte ${at}`);
    assert.equal(damaged.damaged[0].stream, 0, `byte ${at}`);
    assert.match(damaged.damaged[0].message, /patch 0: CRC mismatch/, `byte ${at}`);
    assert.deepEqual(damaged.geometry().positions64.slice(), expected, `byte ${at}`);
    damaged.dispose();
  }
  // Forged: the zerotree decoder meets garbage; it must end in an error or a surface.
  for (let k = 0; k < 40; k++) {
    const at = from + Math.floor(rng() * (to - from));
    const error = await decodeError(fixChecksums(flip(file, at, k % 8)));
    if (error) assert.match(error.message, /^patchwave: /);
  }
  const bundle = pw.openBundle(file);
  await bundle.setBase(file.subarray(...layout.base));
  bundle.feedStream(0, file.subarray(from, to - 10));
  assert.throws(() => bundle.finishStream(0), /patch 0: \d+ of \d+ bytes received/);
  assert.throws(() => bundle.feedStream(0, new Uint8Array(11)), /more bytes than its stream/);
  bundle.feedStream(0, file.subarray(to - 10, to));
  bundle.finishStream(0);
  assert.throws(() => bundle.feedStream(0, file.subarray(0, 1)), /more bytes than its stream/);
  assert.throws(() => bundle.feedStream(1, file.subarray(0, 1)), /no stream 1/);
  assert.throws(() => bundle.feedStream(-1, file.subarray(0, 1)), /no stream -1/);
  assert.throws(() => bundle.feedStream(0, 'bytes'), /must be a Uint8Array/);
  assert.throws(() => bundle.geometry(9), /depth 9 out of range/);
  assert.throws(() => bundle.geometry(1.5), /not an integer/);
  bundle.dispose();
  assert.throws(() => bundle.geometry(), /disposed/);
  // A truncated file decodes as the same prefix of the whole file, as natively.
  const short = await pw.decodeBundle(file.subarray(0, to - 1));
  const prefix = await pw.decodeBundle(file, { maxBytes: to - 1 });
  assert.deepEqual(short.geometry().positions64.slice(), prefix.geometry().positions64.slice());
  assert.equal(prefix.geometry().vertexCount, prefix.vertexCount(prefix.levels));
  short.dispose();
  prefix.dispose();
  // A stream cut by rate control finishes without the tail padding.
  const cut = await pw.decodeBundle(cutFile);
  assert.equal(cut.streamFinished(0), true);
  cut.dispose();
  await assertAlive();
});

test('absurd level counts are refused before allocating', async () => {
  const forged = file.slice();
  forged[32 + 24] = 12;  // levels
  assert.throws(() => pw.openBundle(fixChecksums(forged)), /faces at level 12, more than this decoder holds/);
  forged[32 + 24] = 13;
  assert.throws(() => pw.openBundle(fixChecksums(forged)), /13 levels \(at most 12\)/);
  // The same limit guards a hierarchy built from JavaScript.
  assert.throws(() => pw.buildHierarchy(3, [0, 1, 2, 0, 2, 1], 12), /33554432 faces at level 12, more than/);
  const wrongBase = file.slice();
  new DataView(wrongBase.buffer).setUint32(32 + 8, 13, true);  // base vertices
  assert.match((await decodeError(fixChecksums(wrongBase)))?.message ?? '', /base mesh has 12 vertices .* the index says 13/);
  await assertAlive();
});

test('a hundred open/decode/dispose cycles leave memory flat', async () => {
  const draco = await pw.draco();
  const cycle = async () => {
    const bundle = await pw.decodeBundle(file);
    const g = bundle.geometry();
    assert.ok(g.positions.length > 0);
    bundle.dispose();
  };
  for (let i = 0; i < 5; i++) await cycle();
  const before = { used: pw.heapInUse(), memory: pw.memoryBytes, draco: draco.HEAP8.length };
  for (let i = 0; i < 100; i++) await cycle();
  for (let i = 0; i < 20; i++) {
    try { pw.openBundle(flip(file, 40)); } catch { /* refused: nothing may leak either */ }
  }
  const after = { used: pw.heapInUse(), memory: pw.memoryBytes, draco: draco.HEAP8.length };
  assert.deepEqual(after, before);
});
