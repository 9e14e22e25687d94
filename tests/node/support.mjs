// Shared helpers of the Node tests (not a test file itself).
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('../../', import.meta.url));

// The native command-line tool built in the same test run (PATCHWAVE_BIN overrides).
export function nativeTool() {
  const path = process.env.PATCHWAVE_BIN ?? `${root}build/bin/patchwave`;
  if (!existsSync(path)) throw new Error(`native patchwave not built: ${path}`);
  return path;
}

export function runTool(...args) {
  return execFileSync(nativeTool(), args, { encoding: 'utf8' });
}

// A temporary folder, removed when the process exits.
export function tempDir(prefix = 'patchwave-node-') {
  const dir = mkdtempSync(join(tmpdir(), prefix));
  process.on('exit', () => rmSync(dir, { recursive: true, force: true }));
  return dir;
}

// Deterministic pseudo-random numbers in [0, 1) (mulberry32).
export function random(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

// OBJ vertices (as doubles: the native OBJ writer prints shortest round-trip numbers, so
// parsing gives the decoder's doubles exactly) and 0-based faces.
export function readObj(path) {
  const positions = [];
  const faces = [];
  for (const line of readFileSync(path, 'utf8').split('\n')) {
    if (line.startsWith('v ')) {
      const [, x, y, z] = line.trim().split(/\s+/);
      positions.push(Number(x), Number(y), Number(z));
    } else if (line.startsWith('f ')) {
      const [, a, b, c] = line.trim().split(/\s+/);
      faces.push(Number(a) - 1, Number(b) - 1, Number(c) - 1);
    }
  }
  return { positions: Float64Array.from(positions), faces: Uint32Array.from(faces) };
}

function writeObj(path, positions, faces) {
  const lines = [];
  for (let i = 0; i < positions.length; i += 3) lines.push(`v ${positions[i]} ${positions[i + 1]} ${positions[i + 2]}`);
  for (let i = 0; i < faces.length; i += 3) lines.push(`f ${faces[i] + 1} ${faces[i + 1] + 1} ${faces[i + 2] + 1}`);
  writeFileSync(path, lines.join('\n') + '\n');
}

function readAsciiPly(path) {
  const text = readFileSync(path, 'utf8');
  const lines = text.split('\n');
  const header = lines.indexOf('end_header');
  const vertexCount = Number(/element vertex (\d+)/.exec(text)[1]);
  const faceCount = Number(/element face (\d+)/.exec(text)[1]);
  const positions = [];
  const faces = [];
  for (const line of lines.slice(header + 1, header + 1 + vertexCount))
    positions.push(...line.trim().split(/\s+/).slice(0, 3).map(Number));
  for (const line of lines.slice(header + 1 + vertexCount, header + 1 + vertexCount + faceCount))
    faces.push(...line.trim().split(/\s+/).slice(1, 4).map(Number));
  return { positions, faces };
}

const t = (1 + Math.sqrt(5)) / 2;
const icosahedron = {
  positions: [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
    [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]],
  faces: [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
    [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
    [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]],
};
// A hexagon fan: an open surface (boundary rules of the filter).
const hexagon = {
  positions: [[0, 0, 0], ...Array.from({ length: 6 }, (_, i) => [Math.cos(i * Math.PI / 3), Math.sin(i * Math.PI / 3), 0])],
  faces: Array.from({ length: 6 }, (_, i) => [0, 1 + i, 1 + ((i + 1) % 6)]),
};

// A semi-regular mesh: the base split 1-to-4 `levels` times by the native tool, then
// displaced so that every level has details: the icosphere gets radial bumps, the
// hexagon a height field.
export function makeSemiRegular(dir, name, { shape = 'sphere', levels = 4 } = {}) {
  const base = shape === 'sphere' ? icosahedron : hexagon;
  const basePath = join(dir, `${name}-base.obj`);
  writeObj(basePath, base.positions.flat(), base.faces.flat());
  const fine = join(dir, `${name}-fine.ply`);
  runTool('subdivide', basePath, '--levels', String(levels), '--ascii', '-o', fine);
  const { positions, faces } = readAsciiPly(fine);
  for (let i = 0; i < positions.length; i += 3) {
    const [x, y, z] = positions.slice(i, i + 3);
    if (shape === 'sphere') {
      const r = Math.hypot(x, y, z);
      const s = (1 + 0.08 * Math.sin(5 * x) * Math.cos(4 * y) + 0.03 * Math.sin(11 * z)) / r;
      positions[i] = x * s; positions[i + 1] = y * s; positions[i + 2] = z * s;
    } else {
      positions[i + 2] = 0.15 * Math.sin(4 * x) * Math.cos(3 * y) + 0.05 * Math.sin(9 * x * y);
    }
  }
  const path = join(dir, `${name}.obj`);
  writeObj(path, positions, faces);
  return path;
}

// An irregular box (an OBJ file): the unit cube with each side an n x n grid whose
// vertices are moved within their side or along their edge, diagonals at random; its
// 12 edges are 90-degree creases, which the remesher keeps and the bundle tags.
export function makeIrregularBox(dir, name, { n = 6, seed = 5 } = {}) {
  const rand = random(seed);
  const positions = [], faces = [], index = new Map();
  const vertex = (c) => {
    const key = c.join(',');
    if (!index.has(key)) {
      index.set(key, positions.length / 3);
      for (const k of c) positions.push((k + (k > 0 && k < n ? (rand() - 0.5) * 0.6 : 0)) / n);
    }
    return index.get(key);
  };
  for (let axis = 0; axis < 3; axis++) {
    for (const side of [0, 1]) {
      const u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (let i = 0; i < n; i++) {
        for (let j = 0; j < n; j++) {
          const at = (di, dj) => { const c = [0, 0, 0]; c[axis] = side * n; c[u] = i + di; c[v] = j + dj; return vertex(c); };
          const [a, b, c, d] = [at(0, 0), at(1, 0), at(1, 1), at(0, 1)];
          const pair = rand() < 0.5 ? [[a, b, c], [a, c, d]] : [[a, b, d], [b, c, d]];
          for (const f of pair) faces.push(...(side ? f : [f[0], f[2], f[1]]));
        }
      }
    }
  }
  const path = join(dir, `${name}.obj`);
  writeObj(path, positions, faces);
  return path;
}

// CRC-32 (IEEE), to forge bundles whose checksums still hold.
const crcTable = Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
export function crc32(bytes) {
  let c = 0xffffffff;
  for (const b of bytes) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

// Rewrites the chunk and index CRCs of a bundle after its bytes were changed, so that
// only the decoder's own checks stand between the damage and the output. Walks the
// version 6 index (codec/bundle/FORMAT.md): chunks lie back to back after it, the base's
// CRC is at index byte 20, each stream's in its record after the flags byte (an exact
// tail's, after the stream fields, is left as it is).
export function fixChecksums(bundle) {
  const view = new DataView(bundle.buffer, bundle.byteOffset, bundle.byteLength);
  const indexSize = view.getUint32(12, true);
  let at = 32;
  const varint = () => {
    let value = 0;
    for (let shift = 0; ; shift += 7) {
      const b = bundle[at++];
      value += (b & 0x7f) * 2 ** shift;
      if (!(b & 0x80)) return value;
    }
  };
  let chunk = 32 + indexSize;
  const baseLength = view.getUint32(32 + 16, true);
  view.setUint32(32 + 20, crc32(bundle.subarray(chunk, chunk + baseLength)), true);
  chunk += baseLength;
  at = 32 + 100;
  const patches = varint(), seams = varint();
  // The range-coded partition, after its length (none for one patch).
  if (patches > 1) {
    const partitionBytes = varint();
    at += partitionBytes;
  }
  // Crease edges: a count, then one varint each.
  for (let c = varint(); c > 0; c--) varint();
  for (let s = 0; s < patches + seams; s++) {
    const flags = bundle[at];
    const crcAt = at + 1;
    at += 5;
    const length = varint();
    view.setUint32(crcAt, crc32(bundle.subarray(chunk, chunk + length)), true);
    chunk += length;
    if (flags & 16) at += 8;  // own step
    if (flags & 32) at += 1;  // own normal shift
    if (!(flags & 128)) at += 9;  // box and cone (a seam may imply both)
    if (!(flags & 64)) {
      // Explicit points: their count and all but the last as byte increments. A doubling
      // table's points follow from the length; errors are range-coded after the records.
      const points = varint();
      for (let k = 0; k < points - 1; k++) varint();
    }
  }
  view.setUint32(16, crc32(bundle.subarray(32, 32 + indexSize)), true);
  view.setUint32(28, crc32(bundle.subarray(0, 28)), true);
  return bundle;
}
