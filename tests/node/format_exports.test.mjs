// JavaScript reads no bundle layout of its own: sizes, the base's range before the index,
// CRCs, the base chunk's wrapper and fetch grants come from the module (the C++ reader).
// The names of the stream calls before they said 'stream' still work for one version.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { loadPatchwave, fetchGrants } from '../../wasm/index.mjs';
import { crc32, makeSemiRegular, random, runTool, tempDir } from './support.mjs';

const dir = tempDir();
let pw;
let file;

before(async () => {
  const mesh = makeSemiRegular(dir, 'sphere', { shape: 'sphere', levels: 3 });
  runTool('encode', mesh, '-o', join(dir, 'sphere.pwb'), '--segment', 'rule1');
  file = new Uint8Array(readFileSync(join(dir, 'sphere.pwb')));
  pw = await loadPatchwave();
});

test('a bundle\'s first bytes: what they need, then the sizes, then the base, as the index says', () => {
  const bundle = pw.openBundle(file);
  const { index } = bundle;
  const base = index.chunks.find((c) => c.kind === 'base');
  const indexEnd = pw.headerAndIndexSize(file);
  bundle.dispose();
  let stages = new Set();
  for (let n = 0; n <= indexEnd; n++) {
    const prefix = pw.bundlePrefix(file.subarray(0, n));
    stages.add(prefix.needed);
    if (prefix.needed > n) {
      // Not yet: what it needs is more than it had, and grows towards the base's fields.
      assert.equal(prefix.base, null, `${n} bytes`);
      continue;
    }
    assert.equal(prefix.needed, 0, `${n} bytes`);
    assert.equal(prefix.headerAndIndexSize, indexEnd);
    assert.equal(prefix.fileSize, index.fileSize);
    assert.deepEqual(prefix.base, base, `${n} bytes`);
  }
  assert.equal(stages.size, 3, `needed: ${[...stages]}`);  // the header, the base's fields, nothing
  stages = [...stages];
  assert.ok(stages[0] < stages[1] && stages[1] < indexEnd);
  // Bytes that are not a bundle are refused with the reader's message.
  assert.throws(() => pw.bundlePrefix(new TextEncoder().encode('<!doctype html><html lang="en"><head>')), /not a Patchwave bundle/);
});

test('bytes larger than the module\'s memory go in: the memory grows before they are copied', async () => {
  // A fresh module, so that its memory is the initial one; the input's slot is made first
  // (making it grows memory, which detaches any view of the memory taken before).
  const fresh = await loadPatchwave();
  const before = fresh.memoryBytes;
  const rng = random(9);
  const big = new Uint8Array(before * 2 + 12345);
  for (let i = 0; i < big.length; i += 4096) big[i] = Math.floor(rng() * 256);
  assert.equal(fresh.crc32(big), crc32(big));
  assert.ok(fresh.memoryBytes > before, `memory grew from ${before} bytes`);
  // The grown module still reads and decodes a bundle as another one does.
  const mine = await fresh.decodeBundle(file), theirs = await pw.decodeBundle(file);
  assert.deepEqual(mine.geometry.positions, theirs.geometry.positions);
  assert.deepEqual(mine.geometry.indices, theirs.geometry.indices);
});

test('crc32 is the bundle\'s checksum; the base chunk\'s Draco bytes are where the module says', () => {
  const rng = random(4);
  const bytes = Uint8Array.from({ length: 1000 }, () => Math.floor(rng() * 256));
  for (const n of [0, 1, 7, 1000]) assert.equal(pw.crc32(bytes.subarray(0, n)), crc32(bytes.subarray(0, n)));
  const bundle = pw.openBundle(file);
  for (const c of bundle.index.chunks) assert.equal(pw.crc32(file.subarray(c.offset, c.offset + c.length)), c.crc32);
  const { offset, length } = bundle.baseRange;
  const chunk = file.subarray(offset, offset + length);
  const draco = pw.baseChunkDraco(chunk);
  assert.equal(draco.offset + draco.length, chunk.length);
  assert.throws(() => pw.baseChunkDraco(chunk.subarray(0, 3)), /base chunk: 3 bytes, too short/);
  assert.throws(() => pw.baseChunkDraco(chunk.subarray(0, draco.offset + 1)), /Draco length \d+ exceeds/);
  bundle.dispose();
});

test('fetch grants come from the module: per bundle, per index, and with streams skipped', () => {
  const bundle = pw.openBundle(file);
  const total = bundle.index.fetchOrder.reduce((n, step) => Math.max(n, step.bytes), 0) * bundle.streamCount;
  for (const budget of [0, 1, 100, 1000, total, Infinity]) {
    const grant = bundle.fetchGrants(budget);
    assert.equal(grant.length, bundle.streamCount);
    assert.deepEqual(pw.fetchGrants(bundle.index, budget), grant);
    assert.ok(grant.reduce((a, b) => a + b, 0) <= budget);
    grant.forEach((n, s) => assert.ok(n <= bundle.stream(s).length));
    const odd = bundle.fetchGrants(budget, (s) => s % 2 === 1);
    odd.forEach((n, s) => { if (s % 2 === 0) assert.equal(n, 0); });
  }
  assert.deepEqual(bundle.fetchGrants(Infinity), Array.from({ length: bundle.streamCount }, (_, s) => bundle.stream(s).length));
  bundle.dispose();
});

test('deprecated names still work: feed, finish, drop, bytesReceived, finished, damaged[].patch, fetchGrants()', async () => {
  const bundle = pw.openBundle(file);
  const { offset, length } = bundle.baseRange;
  await bundle.setBase(file.subarray(offset, offset + length));
  const patch = bundle.stream(0);
  bundle.feed(0, file.subarray(patch.offset, patch.offset + 5));
  assert.equal(bundle.bytesReceived(0), 5);
  assert.equal(bundle.streamBytesReceived(0), 5);
  bundle.feed(0, file.subarray(patch.offset + 5, patch.offset + patch.length));
  assert.equal(bundle.finished(0), false);
  bundle.finish(0);
  assert.equal(bundle.finished(0), true);
  assert.equal(bundle.streamFinished(0), true);
  bundle.drop(0);
  assert.equal(bundle.bytesReceived(0), 0);
  // They keep taking patch numbers: a seam's stream number is refused.
  assert.throws(() => bundle.feed(bundle.patchCount, new Uint8Array(1)), new RegExp(`no patch ${bundle.patchCount}`));
  assert.deepEqual(fetchGrants(bundle.index, 700), bundle.fetchGrants(700));
  assert.deepEqual(fetchGrants(bundle.index, 700, (s) => s > 0), bundle.fetchGrants(700, (s) => s > 0));
  bundle.dispose();
  const damagedFile = file.slice();
  damagedFile[patch.offset + Math.floor(patch.length / 2)] ^= 1;
  const damaged = await pw.decodeBundle(damagedFile);
  assert.equal(damaged.damaged.length, 1);
  assert.equal(damaged.damaged[0].stream, 0);
  assert.equal(damaged.damaged[0].patch, 0);
  damaged.dispose();
});
