// Writes the built-in default model, the Stanford bunny of npm's `bunny` package
// (public domain per its package), as an OBJ file: node server/sample.mjs OUT.obj
import { writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';

const out = process.argv[2];
if (!out) {
  console.error('usage: node server/sample.mjs OUT.obj');
  process.exit(2);
}
const bunny = createRequire(import.meta.url)('bunny');
const lines = bunny.positions.map((p) => `v ${p[0]} ${p[1]} ${p[2]}`);
for (const c of bunny.cells) lines.push(`f ${c[0] + 1} ${c[1] + 1} ${c[2] + 1}`);
writeFileSync(out, lines.join('\n') + '\n');
console.log(`${out}: ${bunny.positions.length} vertices, ${bunny.cells.length} faces (npm bunny)`);
