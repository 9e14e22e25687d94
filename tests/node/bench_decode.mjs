// Decode benchmark: WebAssembly (Node) against native, in the same run, and module size.
// Not a test file (node --test skips it): run it by hand after `bash .ci/build`.
//
//   node tests/node/bench_decode.mjs [--repeat N] [--rounds N] [MESH.ply ...]
//
// Default meshes: bunny_sgim_sr7 from ../shared/data (and a remeshed horse once the
// native tool has a `remesh` command). Each is encoded whole by the native tool, then
// decoded fully (header, index, Draco base, stream, synthesis of the finest level, the
// renderer's arrays) alternately by build/tests/decode/bench_decode and by the module,
// `rounds` times `repeat` decodes each. Targets: WebAssembly / native at most 1.5, the
// module under 150 KB gzip.
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';
import { loadPatchwave } from '../../wasm/index.mjs';
import { nativeTool, readObj, tempDir } from './support.mjs';

const root = fileURLToPath(new URL('../../', import.meta.url));
const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  const [value] = args.splice(i, 2).slice(1);
  return Number(value);
};
const repeat = option('--repeat', 10);
const rounds = option('--rounds', 3);
const benchTool = process.env.PATCHWAVE_BENCH_DECODE ?? join(root, 'build/tests/decode/bench_decode');
const shared = join(root, '../shared/data');

console.log(`# reproduce: node tests/node/bench_decode.mjs --repeat ${repeat} --rounds ${rounds}${args.length ? ' ' + args.join(' ') : ''}`);
console.log('#   (after bash .ci/build; native: build/bin/patchwave, build/tests/decode/bench_decode)');

const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const kb = (n) => `${(n / 1024).toFixed(1)} KB`;
const dir = tempDir('patchwave-bench-');

// Module size: what a page downloads for the decoder.
function sizes(files) {
  let raw = 0, gzip = 0;
  for (const f of files) {
    const bytes = readFileSync(f);
    raw += bytes.length;
    gzip += gzipSync(bytes, { level: 9 }).length;
  }
  return { raw, gzip };
}
const module = sizes([join(root, 'wasm/dist/patchwave.wasm'), join(root, 'wasm/dist/patchwave.mjs'), join(root, 'wasm/index.mjs')]);
const dracoDir = join(root, 'node_modules/draco3d');
const draco = sizes([join(dracoDir, 'draco_decoder.wasm'), join(dracoDir, 'draco_decoder_nodejs.js')]);
console.log(`module (patchwave.wasm + patchwave.mjs + index.mjs): ${kb(module.raw)} raw, ${kb(module.gzip)} gzip ` +
            `(target < 150 KB gzip: ${module.gzip < 150 * 1024 ? 'met' : 'NOT met'})`);
console.log(`draco3d decoder (draco_decoder.wasm + glue), loaded beside it: ${kb(draco.raw)} raw, ${kb(draco.gzip)} gzip; ` +
            `both: ${kb(module.raw + draco.raw)} raw, ${kb(module.gzip + draco.gzip)} gzip`);

const meshes = args.length ? args : [join(shared, 'bunny_sgim_sr7.ply')].filter(existsSync);
if (!args.length && existsSync(join(shared, 'horse.ply'))) {
  const help = execFileSync(nativeTool(), ['--help'], { encoding: 'utf8' });
  if (/\bremesh\b/.test(help)) {
    const out = join(dir, 'horse_sr.ply');
    try {
      execFileSync(nativeTool(), ['remesh', join(shared, 'horse.ply'), '-o', out], { stdio: 'ignore' });
      meshes.push(out);
    } catch (error) {
      console.log(`horse: remesh failed (${error.message.split('\n')[0]}); skipped`);
    }
  } else {
    console.log('horse: the native tool has no remesh command yet; skipped');
  }
}
if (!meshes.length) {
  console.log(`no meshes: ${shared} is missing; pass MESH.ply arguments`);
  process.exit(0);
}
if (!existsSync(benchTool)) {
  console.error(`native benchmark not built: ${benchTool} (bash .ci/build native)`);
  process.exit(1);
}

const pw = await loadPatchwave();
await pw.draco();
let allMet = true;
for (const mesh of meshes) {
  const name = mesh.split('/').pop().replace(/\.[^.]+$/, '');
  const bundlePath = join(dir, `${name}.pwb`);
  execFileSync(nativeTool(), ['encode', mesh, '-o', bundlePath], { stdio: 'ignore' });
  const file = new Uint8Array(readFileSync(bundlePath));

  // Same surface as the native decoder, bit for bit.
  const nativeObj = join(dir, `${name}.obj`);
  execFileSync(nativeTool(), ['decode', bundlePath, '-o', nativeObj], { stdio: 'ignore' });
  const expected = readObj(nativeObj).positions;
  const check = await pw.decodeBundle(file);
  const got = check.geometry().positions64;
  const identical = got.length === expected.length && got.every((x, i) => x === expected[i]);
  check.dispose();

  const wasm = { total: [], setup: [], geometry: [] };
  const native = { total: [], decode: [], geometry: [] };
  for (let i = 0; i < 3; i++) (await pw.decodeBundle(file)).dispose();  // JIT tiers up
  for (let r = 0; r < rounds; r++) {
    const line = execFileSync(benchTool, [bundlePath, '--repeat', String(repeat)], { encoding: 'utf8' });
    const n = JSON.parse(line);
    native.total.push(n.total_ms);
    native.decode.push(n.decode_ms);
    native.geometry.push(n.geometry_ms);
    for (let k = 0; k < repeat; k++) {
      const t0 = performance.now();
      const bundle = await pw.decodeBundle(file);
      const t1 = performance.now();
      bundle.geometry();
      const t2 = performance.now();
      bundle.dispose();
      wasm.setup.push(t1 - t0);
      wasm.geometry.push(t2 - t1);
      wasm.total.push(t2 - t0);
    }
  }
  const index = pw.openBundle(file).index;
  const vertices = expected.length / 3;
  const ratio = median(wasm.total) / median(native.total);
  allMet &&= ratio <= 1.5 && identical;
  console.log(`\n${name}: ${vertices} vertices, ${index.baseFaces << (2 * index.levels)} faces, ` +
              `${index.levels} levels, bundle ${file.length} bytes; positions bit-identical to native: ${identical ? 'yes' : 'NO'}`);
  console.log(`  native        ${median(native.total).toFixed(2)} ms a decode (median of ${rounds} runs x ${repeat}; ` +
              `decode + synthesis ${median(native.decode).toFixed(2)}, arrays ${median(native.geometry).toFixed(2)})`);
  console.log(`  WebAssembly   ${median(wasm.total).toFixed(2)} ms a decode (median of ${wasm.total.length}; ` +
              `open + base + stream ${median(wasm.setup).toFixed(2)}, synthesis + arrays ${median(wasm.geometry).toFixed(2)}; ` +
              `best ${Math.min(...wasm.total).toFixed(2)})`);
  console.log(`  WebAssembly / native = ${ratio.toFixed(2)} (target <= 1.5: ${ratio <= 1.5 ? 'met' : 'NOT met'})`);
}
process.exitCode = allMet ? 0 : 1;
