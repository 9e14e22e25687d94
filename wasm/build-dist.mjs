// Writes dist/index.mjs, the copy of the module's JavaScript that pages load: index.mjs
// minified (esbuild, a devDependency). index.mjs stays the readable source; the build runs
// this after linking (wasm/CMakeLists.txt):
//
//   node wasm/build-dist.mjs
//
// The copy sits in dist/ beside the .wasm, so index.mjs's path into dist/ loses that
// folder; it is checked to be there, so that a change to index.mjs cannot leave the copy
// pointing elsewhere. Node's fs and draco3d stay imports (Node only; the page's).
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
let esbuild;
try {
  esbuild = await import('esbuild');
} catch {
  console.error('build-dist: esbuild is missing (npm ci installs it)');
  process.exit(1);
}
const source = readFileSync(join(here, 'index.mjs'), 'utf8');
const path = "'./dist/patchwave.wasm'";
if (source.split(path).length !== 2) {
  console.error(`build-dist: index.mjs should name ${path} once`);
  process.exit(1);
}
const { code } = await esbuild.transform(source.replace(path, "'./patchwave.wasm'"), {
  minify: true,
  format: 'esm',
  target: 'es2022',
  banner: '// Patchwave decoder, built from wasm/index.mjs by wasm/build-dist.mjs',
  sourcefile: 'index.mjs',
});
writeFileSync(join(here, 'dist', 'index.mjs'), code);
