// The WebAssembly hierarchy numbers vertices, edges and faces exactly as the native code:
// the native `patchwave subdivide` writes the level-3 icosahedron, the module rebuilds it
// from the base alone, and the two face arrays must be identical.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { loadPatchwave } from '../../wasm/index.mjs';
import { nativeTool } from './support.mjs';

const t = (1 + Math.sqrt(5)) / 2;
const icoPositions = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
  [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]];
const icoFaces = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
  [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
  [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]];

function readAsciiPlyFaces(text) {
  const lines = text.split('\n');
  const header = lines.indexOf('end_header');
  const vertices = Number(/element vertex (\d+)/.exec(text)[1]);
  const faces = Number(/element face (\d+)/.exec(text)[1]);
  const out = [];
  for (const line of lines.slice(header + 1 + vertices, header + 1 + vertices + faces)) {
    const [n, ...idx] = line.trim().split(/\s+/).map(Number);
    assert.equal(n, 3);
    out.push(...idx);
  }
  return Uint32Array.from(out);
}

test('level-3 icosahedron: wasm numbering equals native', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'patchwave-node-'));
  try {
    const obj = icoPositions.map((p) => `v ${p.join(' ')}`).concat(
      icoFaces.map((f) => `f ${f.map((i) => i + 1).join(' ')}`)).join('\n');
    writeFileSync(join(dir, 'ico.obj'), obj + '\n');
    execFileSync(nativeTool(), ['subdivide', join(dir, 'ico.obj'), '--levels', '3', '--ascii',
      '-o', join(dir, 'ico3.ply')]);
    const nativeFaces = readAsciiPlyFaces(readFileSync(join(dir, 'ico3.ply'), 'utf8'));
    const info = JSON.parse(execFileSync(nativeTool(), ['info', '--json', join(dir, 'ico3.ply')]));

    const pw = await loadPatchwave();
    const h = pw.buildHierarchy(12, icoFaces.flat(), 3);
    assert.equal(h.levels, 3);
    for (let j = 0; j <= 3; j++) assert.equal(h.faceCount(j), 20 * 4 ** j);
    for (let j = 0; j < 3; j++) assert.equal(h.vertexCount(j + 1), h.vertexCount(j) + h.edgeCount(j));
    assert.equal(h.vertexCount(3), info.vertices);
    assert.equal(h.faceCount(3), info.faces);
    assert.equal(h.edgeCount(3), info.edges);
    assert.equal(info.subdivision_levels, 3);
    assert.deepEqual(h.faces(3).slice(), nativeFaces);
    h.dispose();
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('an invalid base raises an Error with the decoder message', async () => {
  const pw = await loadPatchwave();
  assert.throws(() => pw.buildHierarchy(3, [0, 1, 7], 1), /face 0 names vertex 7 of 3/);
  assert.throws(() => pw.buildHierarchy(3, [0, 1], 1), /not a multiple of 3/);
  const fin = [0, 1, 2, 1, 0, 3, 0, 1, 4];
  assert.throws(() => pw.buildHierarchy(5, fin, 1), /non-manifold/);
  // The module survives its errors.
  const h = pw.buildHierarchy(12, icoFaces.flat(), 1);
  assert.equal(h.faceCount(1), 80);
  h.dispose();
});
