// Decode benchmark: WebAssembly (Node) against native and against Draco's WebAssembly
// decoder, in the same run, and module size. Not a test file (node --test skips it): run
// it by hand after `bash .ci/build` (and `draco_encoder`, apt package draco, for Draco).
//
//   node tests/node/bench_decode.mjs [--repeat N] [--rounds N] [MESH ...]
//
// Default meshes from ../shared/data: bunny_sgim_sr7 (semi-regular already) and horse
// (remeshed by `patchwave encode`). Each is encoded whole by the native tool with the
// defaults, then decoded fully (header, index, Draco base, streams, synthesis of the
// finest level, the renderer's arrays, positions, normals and indices copied out) in
// rounds that alternate build/tests/decode/bench_decode (native, in-process), the module
// and, when draco_encoder is there, draco3d on the original mesh encoded by Draco
// (`draco_encoder -qp 14 -cl 7`; decoded as three.js's DRACOLoader does: positions and
// indices copied out of Draco's heap). `rounds` times `repeat` decodes each; medians.
// Speed is in triangles a second of each decoder's own output. Targets: WebAssembly at
// least draco3d's triangles a second, native at least twice that; WebAssembly / native
// at most 1.5 ms for ms; the module at most 60 KB gzip.
import { execFileSync, spawn } from 'node:child_process';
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
const rounds = option('--rounds', 5);
const benchTool = process.env.PATCHWAVE_BENCH_DECODE ?? join(root, 'build/tests/decode/bench_decode');
const shared = join(root, '../shared/data');

console.log(`# reproduce: node tests/node/bench_decode.mjs --repeat ${repeat} --rounds ${rounds}${args.length ? ' ' + args.join(' ') : ''}`);
console.log('#   (after bash .ci/build; native: build/bin/patchwave, build/tests/decode/bench_decode; Draco: draco_encoder)');

const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const kb = (n) => `${(n / 1024).toFixed(1)} KB`;
const mtri = (faces, ms) => (faces / ms / 1000).toFixed(2);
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
// Pages load dist/patchwave.wasm and dist/index.mjs (index.mjs minified: wasm/build-dist.mjs).
const files = ['wasm/dist/patchwave.wasm', 'wasm/dist/index.mjs', 'wasm/index.mjs'].map((f) => join(root, f));
const module = sizes(files.slice(0, 2));
const parts = files.map((f) => sizes([f]));
const dracoDir = join(root, 'node_modules/draco3d');
const dracoSize = sizes([join(dracoDir, 'draco_decoder.wasm'), join(dracoDir, 'draco_decoder_nodejs.js')]);
console.log(`module (patchwave.wasm + dist/index.mjs): ${kb(module.raw)} raw, ${kb(module.gzip)} gzip ` +
            `(target <= 60 KB gzip: ${module.gzip <= 60 * 1024 ? 'met' : 'NOT met'}; wasm ${kb(parts[0].gzip)}, ` +
            `dist/index.mjs ${kb(parts[1].gzip)}, index.mjs unminified ${kb(parts[2].gzip)} gzip)`);
console.log(`draco3d decoder (draco_decoder.wasm + glue), loaded beside it: ${kb(dracoSize.raw)} raw, ${kb(dracoSize.gzip)} gzip; ` +
            `both: ${kb(module.raw + dracoSize.raw)} raw, ${kb(module.gzip + dracoSize.gzip)} gzip`);

const meshes = args.length ? args : ['bunny_sgim_sr7.ply', 'horse.ply'].map((f) => join(shared, f)).filter(existsSync);
if (!meshes.length) {
  console.log(`no meshes: ${shared} is missing; pass MESH arguments`);
  process.exit(0);
}
if (!existsSync(benchTool)) {
  console.error(`native benchmark not built: ${benchTool} (bash .ci/build native)`);
  process.exit(1);
}
const haveDraco = (() => {
  try {
    execFileSync('draco_encoder', ['--help'], { stdio: 'ignore' });
    return true;
  } catch (error) {
    return error.status !== undefined && error.code !== 'ENOENT';
  }
})();
if (!haveDraco) console.log('draco_encoder not found (apt package draco): no draco3d comparison');

// One full decode by draco3d, as three.js's DRACOLoader does it: the mesh, then its
// indices and positions copied out of Draco's heap.
function dracoDecode(draco, bytes) {
  const decoder = new draco.Decoder();
  const mesh = new draco.Mesh();
  try {
    const status = decoder.DecodeArrayToMesh(bytes, bytes.byteLength, mesh);
    if (!status.ok() || mesh.ptr === 0) throw new Error(`Draco: ${status.error_msg()}`);
    const faces = mesh.num_faces();
    const indexBytes = faces * 3 * 4;
    let ptr = draco._malloc(indexBytes);
    decoder.GetTrianglesUInt32Array(mesh, indexBytes, ptr);
    const index = new Uint32Array(draco.HEAPF32.buffer, ptr, faces * 3).slice();
    draco._free(ptr);
    const attribute = decoder.GetAttribute(mesh, decoder.GetAttributeId(mesh, draco.POSITION));
    const values = mesh.num_points() * attribute.num_components();
    ptr = draco._malloc(values * 4);
    decoder.GetAttributeDataArrayForAllPoints(mesh, attribute, draco.DT_FLOAT32, values * 4, ptr);
    const position = new Float32Array(draco.HEAPF32.buffer, ptr, values).slice();
    draco._free(ptr);
    return { faces, index, position };
  } finally {
    draco.destroy(mesh);
    draco.destroy(decoder);
  }
}

// One full decode by the module: decodeBundle, geometry(), and the arrays a renderer
// keeps copied out of module memory.
async function patchwaveDecode(pw, file) {
  const t0 = performance.now();
  const bundle = await pw.decodeBundle(file);
  const t1 = performance.now();
  const g = bundle.geometry();
  const kept = [g.positions.slice(), g.normals.slice(), g.indices.slice()];
  const t2 = performance.now();
  bundle.dispose();
  return { setup: t1 - t0, geometry: t2 - t1, total: t2 - t0, faces: kept[2].length / 3 };
}

// The native rounds run in bench_decode processes started by a small shell started
// first: a process that forks keeps write-protected (and split huge) pages afterwards,
// which slowed this process's WebAssembly decodes by up to 2x once its memory had grown.
const runner = spawn('sh', ['-c', 'while read -r bundle n; do "$0" "$bundle" --repeat "$n" || echo "{}"; done', benchTool],
                     { stdio: ['pipe', 'pipe', 'inherit'] });
runner.stdout.setEncoding('utf8');
let runnerOutput = '';
let runnerWaiting = null;
runner.stdout.on('data', (text) => {
  runnerOutput += text;
  const end = runnerOutput.indexOf('\n');
  if (end < 0 || !runnerWaiting) return;
  const line = runnerOutput.slice(0, end);
  runnerOutput = runnerOutput.slice(end + 1);
  const resolve = runnerWaiting;
  runnerWaiting = null;
  resolve(JSON.parse(line));
});
const nativeRound = (bundlePath) => new Promise((resolve) => {
  runnerWaiting = resolve;
  runner.stdin.write(`${bundlePath} ${repeat}\n`);
});

// Encodes `mesh` with the native tool (and Draco) and decodes it natively, before the
// module is loaded (see the runner).
function prepare(mesh) {
  const name = mesh.split('/').pop().replace(/\.[^.]+$/, '');
  const bundlePath = join(dir, `${name}.pwb`);
  execFileSync(nativeTool(), ['encode', mesh, '-o', bundlePath], { stdio: 'ignore' });
  let drc = null;
  if (haveDraco && !name.includes('_sr')) {
    const drcPath = join(dir, `${name}.drc`);
    execFileSync('draco_encoder', ['-i', mesh, '-o', drcPath, '-qp', '14', '-cl', '7'], { stdio: 'ignore' });
    drc = new Uint8Array(readFileSync(drcPath));
  }
  const nativeObj = join(dir, `${name}.obj`);
  execFileSync(nativeTool(), ['decode', bundlePath, '-o', nativeObj], { stdio: 'ignore' });
  return { name, bundlePath, file: new Uint8Array(readFileSync(bundlePath)), drc, expected: readObj(nativeObj).positions };
}
const prepared = meshes.map(prepare);

const pw = await loadPatchwave();
const draco = await pw.draco();
let allMet = true;

// Checks the module against the native decoder bit for bit, then runs the alternating
// rounds and prints the figures.
async function benchmark({ name, bundlePath, file, drc, expected }) {
  const check = await pw.decodeBundle(file);
  const got = check.geometry().positions64;
  const identical = got.length === expected.length && got.every((x, i) => x === expected[i]);
  check.dispose();

  const wasm = { total: [], setup: [], geometry: [] };
  const native = { total: [], decode: [], geometry: [], phases: [] };
  const dracoMs = [];
  let faces = 0, dracoFaces = 0;
  for (let i = 0; i < 3; i++) {  // JIT tiers up
    await patchwaveDecode(pw, file);
    if (drc) dracoDecode(draco, drc);
  }
  for (let r = 0; r < rounds; r++) {
    const n = await nativeRound(bundlePath);
    native.total.push(n.total_ms);
    native.decode.push(n.decode_ms);
    native.geometry.push(n.geometry_ms);
    native.phases.push(n.phases_ms);
    for (let k = 0; k < repeat; k++) {
      const w = await patchwaveDecode(pw, file);
      for (const key of Object.keys(wasm)) wasm[key].push(w[key]);
      faces = w.faces;
    }
    for (let k = 0; drc && k < repeat; k++) {
      const t0 = performance.now();
      dracoFaces = dracoDecode(draco, drc).faces;
      dracoMs.push(performance.now() - t0);
    }
  }
  const ratio = median(wasm.total) / median(native.total);
  const phases = Object.keys(native.phases[0]).map((p) => `${p} ${median(native.phases.map((x) => x[p])).toFixed(2)}`);
  console.log(`\n${name}: ${expected.length / 3} vertices, ${faces} faces, bundle ${file.length} bytes; ` +
              `positions bit-identical to native: ${identical ? 'yes' : 'NO'}`);
  console.log(`  native        ${median(native.total).toFixed(2)} ms a decode, ${mtri(faces, median(native.total))} Mtri/s ` +
              `(median of ${rounds} runs x ${repeat}; decode + synthesis ${median(native.decode).toFixed(2)}, ` +
              `arrays ${median(native.geometry).toFixed(2)}; by phase, ms: ${phases.join(', ')})`);
  console.log(`  WebAssembly   ${median(wasm.total).toFixed(2)} ms a decode, ${mtri(faces, median(wasm.total))} Mtri/s ` +
              `(median of ${wasm.total.length}; open + base + streams ${median(wasm.setup).toFixed(2)}, ` +
              `synthesis + arrays + copies ${median(wasm.geometry).toFixed(2)}; best ${Math.min(...wasm.total).toFixed(2)})`);
  console.log(`  WebAssembly / native = ${ratio.toFixed(2)} (target <= 1.5: ${ratio <= 1.5 ? 'met' : 'NOT met'})`);
  allMet &&= identical && ratio <= 1.5;
  if (!drc) return;
  const dracoRate = dracoFaces / median(dracoMs), wasmRate = faces / median(wasm.total);
  const nativeRate = faces / median(native.total);
  console.log(`  draco3d       ${median(dracoMs).toFixed(2)} ms a decode of the original (${dracoFaces} faces, ` +
              `${drc.length} bytes at qp 14), ${mtri(dracoFaces, median(dracoMs))} Mtri/s (median of ${dracoMs.length})`);
  console.log(`  triangles a second: WebAssembly / draco3d = ${(wasmRate / dracoRate).toFixed(2)} (target >= 1: ` +
              `${wasmRate >= dracoRate ? 'met' : 'NOT met'}), native / draco3d = ${(nativeRate / dracoRate).toFixed(2)} ` +
              `(target >= 2: ${nativeRate >= 2 * dracoRate ? 'met' : 'NOT met'})`);
  allMet &&= wasmRate >= dracoRate && nativeRate >= 2 * dracoRate;
}

for (const mesh of prepared) await benchmark(mesh);
runner.stdin.end();
process.exitCode = allMet ? 0 : 1;
