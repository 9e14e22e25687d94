// Whole-chain benchmark (not run in CI): `patchwave encode` on irregular shared meshes
// (remeshed first), the bundle cut at many prefixes (`decode --bytes N`), PSNR of each
// against the ORIGINAL input (`patchwave metric`), bits per ORIGINAL vertex; Draco
// (`draco_encoder -qp 6..16 -cl 7`) on the same originals. Prints one table per mesh and
// writes an SVG plot. Patches are coded one after the other in a bundle, so a prefix of
// the file is a global rate point only with one patch: `--segment none` by default.
//   node tests/remesh/bench_chain.mjs [--out DIR] [--svg FILE] [--segment none|rule1|rule2] [MESH ...]
//   (default meshes: horse bunny venus)
// Needs build/bin/patchwave (or PATCHWAVE_BIN), draco_encoder/draco_decoder, ../shared/data.
import { spawnSync } from 'node:child_process';
import { mkdirSync, statSync, writeFileSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const tool = process.env.PATCHWAVE_BIN ?? join(root, 'build/bin/patchwave');
const data = process.env.PATCHWAVE_SHARED_DATA ?? join(root, '../shared/data');
const args = process.argv.slice(2);
let out = null, svg = null, segment = 'none';
const meshes = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--out') out = args[++i];
  else if (args[i] === '--svg') svg = args[++i];
  else if (args[i] === '--segment') segment = args[++i];
  else meshes.push(args[i]);
}
if (meshes.length === 0) meshes.push('horse', 'bunny', 'venus');
out ??= mkdtempSync(join(tmpdir(), 'patchwave-chain-'));
mkdirSync(out, { recursive: true });

function run(cmd, ...a) {
  const r = spawnSync(cmd, a, { encoding: 'utf8', maxBuffer: 1 << 26 });
  if (r.status !== 0) throw new Error(`${cmd} ${a.join(' ')}: ${r.stderr || r.stdout}`);
  return r.stdout;
}
const psnrOf = (ref, other) => JSON.parse(run(tool, 'metric', '--json', ref, other)).psnr;
const bpvRates = [0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0];
const results = {};

for (const name of meshes) {
  const input = join(data, `${name}.ply`);
  const vertices = JSON.parse(run(tool, 'info', '--json', input)).vertices;
  const pwb = join(out, `${name}.pwb`);
  const t0 = Date.now();
  run(tool, 'encode', input, '-o', pwb, '--segment', segment);
  const encodeSeconds = (Date.now() - t0) / 1000;
  const info = JSON.parse(run(tool, 'info', '--json', pwb));
  const size = statSync(pwb).size;
  const base = info.chunks[0].offset + info.chunks[0].length;  // header, index and base
  const rows = [];
  for (const bpv of [...bpvRates, 8 * size / vertices]) {
    const bytes = Math.min(size, Math.floor(bpv * vertices / 8));
    if (bytes < base + 1) continue;
    const decoded = join(out, `${name}_${bytes}.ply`);
    run(tool, 'decode', pwb, '--bytes', String(bytes), '-o', decoded);
    rows.push({ bytes, bpv: 8 * bytes / vertices, psnr: psnrOf(input, decoded) });
  }
  const draco = [];
  for (let qp = 6; qp <= 16; ++qp) {
    const drc = join(out, `${name}_q${qp}.drc`);
    const back = join(out, `${name}_q${qp}.ply`);
    run('draco_encoder', '-i', input, '-o', drc, '-qp', String(qp), '-cl', '7');
    run('draco_decoder', '-i', drc, '-o', back);
    const bytes = statSync(drc).size;
    draco.push({ qp, bytes, bpv: 8 * bytes / vertices, psnr: psnrOf(input, back) });
  }
  results[name] = { vertices, rows, draco, remesh: info.remesh, base, size, encodeSeconds };

  // An exact-only bundle (the remesh fell short and Draco alone was smaller) records no remesh.
  const coded = info.remesh
    ? `remesh ${info.remesh.vertices} vertices, ${info.levels} levels over ${info.base_faces} base faces, ` +
      `remesh PSNR ${info.remesh.psnr.toFixed(2)} dB`
    : `exact only (${info.exact.position_bits}-bit Draco of the input)`;
  const tail = info.exact?.kind === 'tail' ? `, exact tail ${info.chunks.at(-1).length} B (${info.exact.psnr.toFixed(2)} dB)` : '';
  console.log(`\n${name}: ${vertices} input vertices; ${coded}${tail}; ` +
    `header+index+base ${base} B (${(8 * base / vertices).toFixed(3)} bpv); encode ${encodeSeconds.toFixed(1)} s`);
  console.log('  Patchwave (prefix of the bundle)        Draco -cl 7');
  console.log('      bytes     bpv    PSNR          qp     bytes     bpv    PSNR');
  for (let i = 0; i < Math.max(rows.length, draco.length); ++i) {
    const p = rows[i], d = draco[i];
    const left = p ? `${String(p.bytes).padStart(10)} ${p.bpv.toFixed(3).padStart(7)} ${p.psnr.toFixed(2).padStart(7)}` : ' '.repeat(26);
    const right = d ? `${String(d.qp).padStart(10)} ${String(d.bytes).padStart(9)} ${d.bpv.toFixed(3).padStart(7)} ${d.psnr.toFixed(2).padStart(7)}` : '';
    console.log(`  ${left}    ${right}`);
  }
  // Rate needed for 60 and 70 dB (linear interpolation between measured points).
  const rateAt = (pts, target) => {
    for (let i = 0; i < pts.length; ++i) {
      if (pts[i].psnr >= target) {
        if (i === 0) return pts[0].bpv;
        const a = pts[i - 1], b = pts[i];
        return a.bpv + (b.bpv - a.bpv) * (target - a.psnr) / (b.psnr - a.psnr);
      }
    }
    return Infinity;
  };
  for (const target of [60, 70]) {
    console.log(`  ${target} dB: Patchwave ${rateAt(rows, target).toFixed(3)} bpv, Draco ${rateAt(draco, target).toFixed(3)} bpv`);
  }
}

if (svg) {
  const W = 900, H = 300 * meshes.length, pad = 50;
  let body = '';
  meshes.forEach((name, k) => {
    const r = results[name];
    const y0 = k * 300;
    const x = (bpv) => pad + (Math.log2(bpv) + 3) / 7 * (W - 2 * pad);  // 0.125 .. 16 bpv
    const y = (db) => y0 + 280 - (db - 40) / 60 * 250;                   // 40 .. 100 dB
    const line = (pts, colour) => `<polyline fill="none" stroke="${colour}" stroke-width="2" points="${pts.map((p) => `${x(p.bpv).toFixed(1)},${y(p.psnr).toFixed(1)}`).join(' ')}"/>`;
    body += `<text x="${pad}" y="${y0 + 20}" font-size="14">${name} (${r.vertices} V): PSNR vs bits per original vertex, log scale 0.125-16 bpv, 40-100 dB</text>`;
    for (const db of [60, 70, 80, 90]) body += `<line x1="${pad}" x2="${W - pad}" y1="${y(db)}" y2="${y(db)}" stroke="#ddd"/><text x="10" y="${y(db) + 4}" font-size="10">${db}</text>`;
    for (const b of [0.25, 0.5, 1, 2, 4, 8]) body += `<line y1="${y0 + 30}" y2="${y0 + 280}" x1="${x(b)}" x2="${x(b)}" stroke="#eee"/><text x="${x(b) - 8}" y="${y0 + 295}" font-size="10">${b}</text>`;
    body += line(r.rows, '#c03') + line(r.draco, '#06c');
    body += `<text x="${W - 220}" y="${y0 + 250}" font-size="12" fill="#c03">Patchwave (remeshed)</text><text x="${W - 220}" y="${y0 + 265}" font-size="12" fill="#06c">Draco -qp 6..16 -cl 7</text>`;
  });
  writeFileSync(svg, `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" font-family="sans-serif">${body}</svg>\n`);
  console.log(`\nplot: ${svg}`);
}
console.log(`\nReproduce: node tests/remesh/bench_chain.mjs ${args.join(' ')}`);
