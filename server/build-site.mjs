// Copies the viewer into one folder for any static host (the layout server/viewer.mjs
// serves from the repository's folders):
//   node server/build-site.mjs OUT [BUNDLE.pwb ...]
// OUT/index.html and web/'s scripts; OUT/wasm/dist/ (the module: index.mjs, patchwave.wasm);
// OUT/three/ (three.module.js, OrbitControls, Draco's decoder); OUT/models/ (the bundles).
import { cpSync, existsSync, mkdirSync, readdirSync } from 'node:fs';
import { basename, dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { checkViewerFiles } from './viewer.mjs';

const repo = join(dirname(fileURLToPath(import.meta.url)), '..');
const [out, ...bundles] = process.argv.slice(2);
if (!out) {
  console.error('usage: node server/build-site.mjs OUT [BUNDLE.pwb ...]');
  process.exit(2);
}
const missing = checkViewerFiles();
if (missing.length) {
  console.error(`build-site: ${missing.join('; ')}`);
  process.exit(2);
}
const copy = (from, to) => {
  mkdirSync(dirname(join(out, to)), { recursive: true });
  cpSync(join(repo, from), join(out, to), { recursive: true });
};
// The page and every script beside it (the viewer, the loader and its pieces, the worker).
for (const f of readdirSync(join(repo, 'web')).filter((f) => f === 'index.html' || f.endsWith('.js'))) copy(`web/${f}`, f);
copy('wasm/dist/index.mjs', 'wasm/dist/index.mjs');
copy('wasm/dist/patchwave.wasm', 'wasm/dist/patchwave.wasm');
copy('node_modules/three/build/three.module.js', 'three/build/three.module.js');
copy('node_modules/three/build/three.core.js', 'three/build/three.core.js');
copy('node_modules/three/examples/jsm/controls/OrbitControls.js', 'three/examples/jsm/controls/OrbitControls.js');
for (const f of ['draco_wasm_wrapper.js', 'draco_decoder.wasm']) copy(`node_modules/three/examples/jsm/libs/draco/${f}`, `three/examples/jsm/libs/draco/${f}`);
for (const b of bundles) {
  if (!existsSync(b)) {
    console.error(`build-site: ${b} does not exist`);
    process.exit(2);
  }
  mkdirSync(join(out, 'models'), { recursive: true });
  cpSync(b, join(out, 'models', basename(b)));
}
console.log(`${out}: the viewer${bundles.length ? ` and ${bundles.length} bundle(s) in models/` : ''}; serve it with any static host that honours Range`);
