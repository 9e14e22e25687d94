// Rate benchmark at both ends (issue 20's targets), with the encoder's defaults, against
// Draco in the same run. Per mesh of ../shared/data (default horse, bunny, venus,
// bunny_sgim_sr7): the bundle's bytes, remesh and full-stream PSNR against the original,
// the bits per original vertex (whole bundle prefix, `decode --bytes`) at which 60, 70, 90
// and 100 dB are first reached (bisection to 1 %), and Draco's bytes for the same PSNR
// (`draco_encoder -cl 7` over qp 6..20, interpolated in log bytes between the two qps
// around it). Not a test: run by hand after `bash .ci/build native`.
//   node tests/encode/bench_rates.mjs [--bin PATH] [MESH.ply ...]
import { mkdtempSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { exec, which } from '../corpus/measure.mjs';

const root = fileURLToPath(new URL('../../', import.meta.url));
const { values, positionals } = parseArgs({
  allowPositionals: true,
  options: { bin: { type: 'string', default: process.env.PATCHWAVE_BIN ?? join(root, 'build/bin/patchwave') } },
});
const bin = values.bin;
const shared = join(root, '../shared/data');
const meshes = positionals.length ? positionals : ['horse', 'bunny', 'venus', 'bunny_sgim_sr7'].map((n) => join(shared, `${n}.ply`));
const targets = [60, 70, 90, 100];
const dracoQps = Array.from({ length: 15 }, (_, i) => 6 + i);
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

async function dracoCurve(original) {
  const curve = [];
  for (const qp of dracoQps) {
    const drc = join(dir, 'mesh.drc'), out = join(dir, 'draco.ply');
    await run('draco_encoder', ['-i', original, '-o', drc, '-qp', String(qp), '-cl', '7']);
    await run('draco_decoder', ['-i', drc, '-o', out]);
    curve.push({ qp, bytes: statSync(drc).size, psnr: await psnrOf(original, out) });
  }
  return curve;
}
// Draco's bytes at `target` dB, between the qps around it (null: outside the curve).
function dracoBytes(curve, target) {
  for (let i = 1; i < curve.length; i++) {
    const a = curve[i - 1], b = curve[i];
    if (a.psnr <= target && target <= b.psnr) {
      const t = b.psnr > a.psnr ? (target - a.psnr) / (b.psnr - a.psnr) : 0;
      return Math.exp(Math.log(a.bytes) + t * (Math.log(b.bytes) - Math.log(a.bytes)));
    }
  }
  return curve[0].psnr >= target ? curve[0].bytes : null;
}

if (!which('draco_encoder')) throw new Error('draco_encoder not found (apt package draco)');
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
  const curve = await dracoCurve(original);
  const cells = [];
  for (const target of targets) {
    const bytes = await bytesFor(original, pwb, size, full, target);
    const draco = dracoBytes(curve, target);
    const ratio = bytes !== null && draco ? ` = ${(bytes / draco).toFixed(2)} x` : '';
    cells.push(`${target}: ${bytes === null ? '-' : (8 * bytes / vertices).toFixed(2)} (${bytes ?? '-'} / ${draco ? Math.round(draco) : '-'}${ratio})`);
  }
  console.log(`| ${name} | ${vertices} | ${size} | ${Number.isNaN(remesh) ? '-' : remesh.toFixed(2)} | ${full.toFixed(2)} | ${cells.join('; ')} |`);
}
