// Rate benchmark at both ends (issue 20's targets), with the encoder's defaults, against
// Draco in the same run. Per mesh of ../shared/data (default horse, bunny, venus,
// bunny_sgim_sr7): the bundle's bytes, remesh and full-stream PSNR against the original,
// the bits per original vertex (whole bundle prefix, `decode --bytes`) at which 60, 70, 90
// and 100 dB are first reached (bisection to 1 %), and Draco's bytes for the same PSNR
// (the wild-corpus benchmark's Draco curve, `draco_encoder -cl 7` over qp 6..16, and its
// reading of bytes at a PSNR). Not a test: run by hand after `bash .ci/build native`.
//   node tests/encode/bench_rates.mjs [--bin PATH] [MESH.ply ...]
import { mkdtempSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { bytesAt } from '../corpus/analyse.mjs';
import { dracoCurve, exec, which } from '../corpus/measure.mjs';

const root = fileURLToPath(new URL('../../', import.meta.url));
const { values, positionals } = parseArgs({
  allowPositionals: true,
  options: { bin: { type: 'string', default: process.env.PATCHWAVE_BIN ?? join(root, 'build/bin/patchwave') } },
});
const bin = values.bin;
const shared = join(root, '../shared/data');
const meshes = positionals.length ? positionals : ['horse', 'bunny', 'venus', 'bunny_sgim_sr7'].map((n) => join(shared, `${n}.ply`));
const targets = [60, 70, 90, 100];
const dir = mkdtempSync(join(tmpdir(), 'patchwave-rates-'));
process.on('exit', () => rmSync(dir, { recursive: true, force: true }));

async function run(cmd, argv) {
  const r = await exec(cmd, argv);
  if (r.code !== 0) throw new Error(`${basename(cmd)} ${argv.join(' ')}: ${(r.stderr || r.stdout).trim()}`);
  return r.stdout;
}
const psnrOf = async (original, mesh) => {
  const p = JSON.parse(await run(bin, ['metric', original, mesh, '--json'])).psnr;
  return p === 'inf' ? Infinity : p;
};
const prefixPsnr = async (original, pwb, bytes) => {
  const out = join(dir, 'prefix.ply');
  const r = await exec(bin, ['decode', pwb, '--bytes', String(bytes), '-o', out]);
  return r.code === 0 ? psnrOf(original, out) : -Infinity;  // less than the header, index and base
};

// The fewest prefix bytes whose decode reaches `target` dB (null: the whole bundle does not).
async function bytesFor(original, pwb, size, full, target) {
  if (full < target) return null;
  let lo = 0, hi = size;
  while (hi - lo > Math.max(8, lo / 100)) {
    const mid = Math.floor((lo + hi) / 2);
    if ((await prefixPsnr(original, pwb, mid)) >= target) hi = mid; else lo = mid;
  }
  return hi;
}

// Draco's bytes at `target` dB on its curve (null: not reached at qp 16).
function dracoBytes(curve, target) {
  const at = bytesAt(curve.rows.filter((r) => r.bytes), target);
  return at && at.kind !== 'not reached' ? at.bytes : null;
}

const draco = { encoder: which('draco_encoder'), decoder: which('draco_decoder') };
if (!draco.encoder || !draco.decoder) throw new Error('draco_encoder not found (apt package draco)');
console.log(`# reproduce: node tests/encode/bench_rates.mjs${positionals.length ? ' ' + positionals.join(' ') : ''}`);
console.log('| mesh | vertices | bundle B | remesh dB | full dB | dB: bpv (Patchwave / Draco bytes) |');
console.log('|---|---:|---:|---:|---:|---|');
for (const original of meshes) {
  const name = basename(original).replace(/\.[^.]+$/, '');
  const pwb = join(dir, `${name}.pwb`), whole = join(dir, 'whole.ply');
  const printed = await run(bin, ['encode', original, '-o', pwb]);
  const remesh = Number(/remeshing error.*PSNR ([-\d.]+) dB/.exec(printed)?.[1] ?? NaN);
  const vertices = JSON.parse(await run(bin, ['info', original, '--json'])).vertices;
  await run(bin, ['decode', pwb, '-o', whole, '--progressive']);
  const full = await psnrOf(original, whole);
  const size = statSync(pwb).size;
  const curve = await dracoCurve({ bin, work: dir, draco, metricArgs: [] }, original, name);
  const cells = [];
  for (const target of targets) {
    const bytes = await bytesFor(original, pwb, size, full, target);
    const dracoAt = dracoBytes(curve, target);
    const ratio = bytes !== null && dracoAt ? ` = ${(bytes / dracoAt).toFixed(2)} x` : '';
    cells.push(`${target}: ${bytes === null ? '-' : (8 * bytes / vertices).toFixed(2)} (${bytes ?? '-'} / ${dracoAt ? Math.round(dracoAt) : '-'}${ratio})`);
  }
  console.log(`| ${name} | ${vertices} | ${size} | ${Number.isNaN(remesh) ? '-' : remesh.toFixed(2)} | ${full.toFixed(2)} | ${cells.join('; ')} |`);
}
