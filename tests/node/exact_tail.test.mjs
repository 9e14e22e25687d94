// The exact tail through the WebAssembly module and Draco in JavaScript: the module gives
// its range and checks its bytes, draco3d decodes them to the positions and faces the
// native decoder writes (Draco's decode, bit for bit); the streams' surface before it is
// bit-identical to native; a damaged tail costs only the tail; exact-only bundles decode
// through the ordinary path.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { loadPatchwave, vertexNormals } from '../../wasm/index.mjs';
import { makeSemiRegular, nativeTool, readObj, runTool, tempDir } from './support.mjs';

const dir = tempDir();
let pw;
const bundles = {};

function encode(name, mesh, ...args) {
  const path = join(dir, `${name}.pwb`);
  const report = runTool('encode', mesh, '-o', path, '--segment', 'none', ...args);
  bundles[name] = { path, bytes: new Uint8Array(readFileSync(path)), report };
}

// The native decoder's surface (OBJ: doubles exactly) and what it said on stdout.
function nativeDecode(name, ...args) {
  const out = join(dir, `${name}-${args.join('_')}.obj`);
  const said = runTool('decode', bundles[name].path, '-o', out, ...args);
  return { ...readObj(out), said };
}

before(async () => {
  const sphere = makeSemiRegular(dir, 'sphere', { shape: 'sphere', levels: 4 });
  // A progressive part of at most 600 bytes, then the input itself through Draco.
  encode('tail', sphere, '--exact', '--bytes', '600');
  encode('tail12', sphere, '--exact', '12', '--bytes', '600');
  // A small mesh: Draco alone beats any progressive part in front of it.
  encode('only', makeSemiRegular(dir, 'small', { shape: 'sphere', levels: 2 }), '--exact');
  pw = await loadPatchwave();
});

test('the module gives the exact tail\'s record and range as the native tool prints them', () => {
  const info = JSON.parse(runTool('info', '--json', bundles.tail.path));
  const bundle = pw.openBundle(bundles.tail.bytes);
  const { exact, chunks } = bundle.index;
  assert.equal(info.version, '6.0');
  assert.equal(exact.kind, 'tail');
  assert.equal(exact.positionBits, 14);
  assert.equal(exact.vertices, info.exact.vertices);
  assert.equal(exact.faces, info.exact.faces);
  assert.equal(Math.fround(info.exact.rms), exact.rms);
  assert.deepEqual(chunks, info.chunks);
  const last = chunks.at(-1);
  assert.equal(last.kind, 'exact');
  assert.equal(exact.chunk, chunks.length - 1);
  assert.deepEqual(bundle.exactRange, { offset: last.offset, length: last.length, crc32: last.crc32 });
  assert.equal(last.offset + last.length, bundle.index.fileSize);
  // Last in the file: after every stream, outside the fetch order.
  for (const s of bundle.index.patches) assert.ok(s.offset + s.length <= last.offset);
  assert.ok(bundle.index.fileSize - last.length <= 600);
  bundle.dispose();
});

test('Draco in JavaScript decodes the tail to the native decoder\'s exact mesh', async () => {
  for (const name of ['tail', 'tail12']) {
    const { bytes } = bundles[name];
    const bundle = pw.openBundle(bytes);
    const { offset, length } = bundle.exactRange;
    const exact = await bundle.decodeExact(bytes.subarray(offset, offset + length));
    const native = nativeDecode(name);
    assert.match(native.said, /\(the exact mesh\)/);
    assert.equal(exact.vertexCount * 3, native.positions.length, name);
    assert.equal(exact.vertexCount, bundle.exact.vertices);
    assert.equal(exact.faceCount, bundle.exact.faces);
    assert.deepEqual(Float64Array.from(exact.positions), native.positions, `${name}: positions`);
    assert.deepEqual(exact.indices, native.faces, `${name}: faces`);
    assert.deepEqual(exact.normals, vertexNormals(exact.positions, exact.indices));
    bundle.dispose();
  }
});

test('decodeBundle: the exact mesh with the whole tail, the streams\' surface without it', async () => {
  const { bytes } = bundles.tail;
  const whole = await pw.decodeBundle(bytes);
  const native = nativeDecode('tail');
  assert.deepEqual(Float64Array.from(whole.exactGeometry.positions), native.positions);
  assert.deepEqual(whole.exactGeometry.indices, native.faces);
  assert.equal(whole.exactError, null);
  assert.equal(whole.bytesUsed, bytes.length);
  whole.dispose();

  // Without it (asked, or a prefix short of its end): bit-identical to native.
  const progressive = nativeDecode('tail', '--progressive');
  const asked = await pw.decodeBundle(bytes, { exact: false });
  assert.equal(asked.exactGeometry, null);
  assert.deepEqual(asked.geometry().positions64, progressive.positions);
  asked.dispose();
  const prefix = await pw.decodeBundle(bytes, { maxBytes: bytes.length - 1 });
  assert.equal(prefix.exactGeometry, null);
  assert.equal(prefix.exactError, null);
  assert.deepEqual(prefix.geometry().positions64, nativeDecode('tail', '--prefix', String(bytes.length - 1)).positions);
  assert.deepEqual(prefix.geometry().positions64, progressive.positions);
  prefix.dispose();
});

test('a damaged tail costs only the tail, with the native decoder\'s note', async () => {
  const { bytes } = bundles.tail;
  const bundle = pw.openBundle(bytes);
  const { offset, length } = bundle.exactRange;
  const damaged = bytes.slice();
  damaged[offset + Math.floor(length / 2)] ^= 0x20;
  await assert.rejects(bundle.decodeExact(damaged.subarray(offset, offset + length)), /^Error: patchwave: exact tail: CRC mismatch$/);
  await assert.rejects(bundle.decodeExact(damaged.subarray(offset, offset + length - 1)), /exact tail: \d+ bytes, the index says \d+/);
  bundle.dispose();

  // The native tool warns on stderr with the same note.
  const path = join(dir, 'damaged.pwb');
  writeFileSync(path, damaged);
  const out = join(dir, 'damaged.obj');
  const r = spawnSync(nativeTool(), ['decode', path, '-o', out], { encoding: 'utf8' });
  assert.equal(r.status, 0, r.stderr);
  const decoded = await pw.decodeBundle(damaged);
  assert.equal(decoded.exactGeometry, null);
  assert.equal(r.stderr.trim(), `patchwave: warning: ${path}: ${decoded.exactError.replace(/^patchwave: /, '')}`);
  assert.match(decoded.exactError, /^patchwave: exact tail \(chunk \d+\) dropped: exact tail: CRC mismatch$/);
  assert.deepEqual(decoded.geometry().positions64, readObj(out).positions);
  assert.deepEqual(decoded.damaged, []);
  decoded.dispose();
});

test('an exact-only bundle decodes through the ordinary path: its base is the exact mesh', async () => {
  const { bytes, report } = bundles.only;
  assert.match(report, /exact only: 14-bit Draco of the input as the base/);
  const bundle = await pw.decodeBundle(bytes);
  assert.equal(bundle.exact.kind, 'base');
  assert.equal(bundle.exactRange, null);
  assert.equal(bundle.levels, 0);
  const native = nativeDecode('only');
  assert.match(native.said, /\(the exact mesh\)/);
  const g = bundle.geometry();
  assert.deepEqual(g.positions64, native.positions);
  assert.deepEqual(g.indices, native.faces);
  assert.equal(bundle.bytesUsed, bytes.length);
  bundle.dispose();
});
