// Scale benchmark (issue 18; not in CI): a million-face UV sphere, smooth and with radial
// vertex noise, encoded with the defaults; prints wall time and peak memory of each
// `patchwave encode` (GNU time), and what the encoder chose. Usage:
//   node tests/remesh/bench_scale.mjs [--out build/scale] [--noise 0,0.0005,0.002]
// The target: at most 2 minutes and 2 GB each, on this 2-core machine.
import { execFileSync, spawnSync } from 'node:child_process';
import { mkdirSync, writeFileSync, existsSync } from 'node:fs';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : fallback;
};
const out = resolve(option('--out', join(root, 'build/scale')));
const noises = option('--noise', '0,0.0005').split(',').map(Number);
const tool = process.env.PATCHWAVE_BIN ?? join(root, 'build/bin/patchwave');
const rings = 700, segments = 700;  // 978,600 faces

// A UV sphere of radius 1 as binary PLY, each vertex moved along its normal by a uniform
// random amount of up to `noise` (a share of the diameter), from a fixed seed.
function writeSphere(path, noise) {
  let seed = 12345;
  const rand = () => ((seed = (seed * 1103515245 + 12345) >>> 0) / 2 ** 32);
  const positions = [[0, 0, 1]];
  for (let r = 1; r < rings; r++) {
    for (let s = 0; s < segments; s++) {
      const th = Math.PI * r / rings, ph = 2 * Math.PI * s / segments;
      positions.push([Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th)]);
    }
  }
  positions.push([0, 0, -1]);
  for (const p of positions) {
    const k = 1 + (rand() - 0.5) * 2 * noise * 2;
    for (let i = 0; i < 3; i++) p[i] *= k;
  }
  const at = (r, s) => 1 + (r - 1) * segments + (s % segments);
  const faces = [];
  const south = positions.length - 1;
  for (let s = 0; s < segments; s++) faces.push([0, at(1, s), at(1, s + 1)]);
  for (let r = 1; r + 1 < rings; r++) {
    for (let s = 0; s < segments; s++) {
      faces.push([at(r, s), at(r + 1, s), at(r + 1, s + 1)], [at(r, s), at(r + 1, s + 1), at(r, s + 1)]);
    }
  }
  for (let s = 0; s < segments; s++) faces.push([south, at(rings - 1, s + 1), at(rings - 1, s)]);
  const header = `ply\nformat binary_little_endian 1.0\nelement vertex ${positions.length}\n` +
    'property float x\nproperty float y\nproperty float z\n' +
    `element face ${faces.length}\nproperty list uchar int vertex_indices\nend_header\n`;
  const body = Buffer.alloc(positions.length * 12 + faces.length * 13);
  let o = 0;
  for (const p of positions) for (const x of p) { body.writeFloatLE(x, o); o += 4; }
  for (const f of faces) {
    body.writeUInt8(3, o++);
    for (const v of f) { body.writeInt32LE(v, o); o += 4; }
  }
  writeFileSync(path, Buffer.concat([Buffer.from(header), body]));
  return faces.length;
}

mkdirSync(out, { recursive: true });
console.log(`# ${tool}; load average ${execFileSync('cat', ['/proc/loadavg'], { encoding: 'utf8' }).trim()}`);
console.log('| mesh | faces | wall s | CPU s | peak MB | bundle bytes | remesh | remesh stages | sizing |');
console.log('|---|---|---|---|---|---|---|---|---|');
for (const noise of noises) {
  const name = `sphere-noise-${noise}`;
  const ply = join(out, `${name}.ply`);
  const faces = existsSync(ply) ? rings * segments * 2 - 2 * segments : writeSphere(ply, noise);
  const r = spawnSync('/usr/bin/time', ['-f', 'TIME %e %M %U %S', tool, 'encode', ply, '-o', join(out, `${name}.pwb`)],
    { encoding: 'utf8', timeout: 20 * 60 * 1000 });
  const time = /TIME ([\d.]+) (\d+) ([\d.]+) ([\d.]+)/.exec(r.stderr ?? '');
  const bytes = /: (\d+) bytes/.exec(r.stdout ?? '')?.[1] ?? '-';
  const psnr = /PSNR ([\d.]+) dB/.exec(r.stdout ?? '')?.[1] ?? '-';
  const sizing = /sizing: (.*)/.exec(r.stdout ?? '')?.[1] ?? (r.status === 0 ? '-' : `failed: ${r.stderr.trim().split('\n').at(-1)}`);
  const stages = /time [\d.]+ s \((.*)\)/.exec(r.stdout ?? '')?.[1] ?? '-';
  const cpu = time ? (Number(time[3]) + Number(time[4])).toFixed(1) : '-';
  console.log(`| ${name} | ${faces} | ${time?.[1] ?? '-'} | ${cpu} | ${time ? Math.round(time[2] / 1024) : '-'} | ${bytes} | ${psnr} dB | ${stages} | ${sizing} |`);
}
