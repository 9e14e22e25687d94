// INTERIM, until `patchwave encode` takes irregular meshes (remeshing): makes a
// semi-regular stand-in for the built-in bunny so that the main command has a bundle to
// serve. An octahedron is subdivided `levels` times 1-to-4, its vertices are pushed onto
// the unit sphere, and each is moved to where the ray from the bunny's centroid in its
// direction last leaves the bunny (npm `bunny`). The bunny is not star-shaped about its
// centroid, so the ears are webbed; the result is a genuine subdivision-connectivity
// mesh with an octahedral base, which is what the codec needs.
//   node server/interim-sphere-sample.mjs OUT.obj [--levels 6]
import { writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { parseArgs } from 'node:util';

const { values, positionals } = parseArgs({
  allowPositionals: true,
  options: { levels: { type: 'string', default: '6' } },
});
const out = positionals[0];
const levels = Number(values.levels);
if (!out || !Number.isInteger(levels) || levels < 0 || levels > 8) {
  console.error('usage: node server/interim-sphere-sample.mjs OUT.obj [--levels 0..8]');
  process.exit(2);
}

// Octahedron, then midpoint subdivision with nested vertex numbering.
const verts = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]];
let faces = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
for (let l = 0; l < levels; l++) {
  const mid = new Map();
  const odd = (a, b) => {
    const key = a < b ? `${a},${b}` : `${b},${a}`;
    let v = mid.get(key);
    if (v === undefined) {
      const p = verts[a].map((x, i) => x + verts[b][i]);
      const n = Math.hypot(...p);
      v = verts.push(p.map((x) => x / n)) - 1;
      mid.set(key, v);
    }
    return v;
  };
  const next = [];
  for (const [a, b, c] of faces) {
    const ab = odd(a, b), bc = odd(b, c), ca = odd(c, a);
    next.push([a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]);
  }
  faces = next;
}

const bunny = createRequire(import.meta.url)('bunny');
const P = bunny.positions;
const centre = [0, 1, 2].map((i) => P.reduce((s, p) => s + p[i], 0) / P.length);
const tris = bunny.cells.map((c) => c.map((k) => P[k]));

// The farthest hit of the ray centre + t·d over all triangles (Möller-Trumbore).
function farthestHit(d) {
  let best = -1;
  for (const [a, b, c] of tris) {
    const e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    const e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    const p = [d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]];
    const det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (Math.abs(det) < 1e-12) continue;
    const inv = 1 / det;
    const s = [centre[0] - a[0], centre[1] - a[1], centre[2] - a[2]];
    const u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) * inv;
    if (u < 0 || u > 1) continue;
    const q = [s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]];
    const v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) * inv;
    if (v < 0 || u + v > 1) continue;
    const t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) * inv;
    if (t > best) best = t;
  }
  return best;
}

const lines = [];
for (const d of verts) {
  const t = farthestHit(d);
  if (t <= 0) throw new Error('interim sample: a ray from the centroid missed the bunny');
  lines.push(`v ${centre[0] + t * d[0]} ${centre[1] + t * d[1]} ${centre[2] + t * d[2]}`);
}
for (const [a, b, c] of faces) lines.push(`f ${a + 1} ${b + 1} ${c + 1}`);
writeFileSync(out, lines.join('\n') + '\n');
console.log(`${out}: ${verts.length} vertices, ${faces.length} faces, ${levels} levels over an octahedron ` +
  '(interim semi-regular stand-in for the npm bunny)');
