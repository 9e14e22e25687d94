// Writes dist/index.mjs, the copy of the module's JavaScript that pages load: index.mjs and
// the Emscripten glue (dist/patchwave.mjs) as one minified ES module (esbuild, a
// devDependency). index.mjs stays the readable source; the build runs this after linking
// (wasm/CMakeLists.txt):
//
//   node wasm/build-dist.mjs
//
// The copy sits in dist/ beside the .wasm, so index.mjs's paths into dist/ lose that
// folder; both are checked to be there, so that a change to index.mjs cannot leave the
// copy pointing elsewhere. Node's fs and draco3d stay imports (Node only; the page's).
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const dist = join(here, 'dist');
let esbuild;
try {
  esbuild = await import('esbuild');
} catch {
  console.error('build-dist: esbuild is missing (npm ci installs it)');
  process.exit(1);
}
const source = readFileSync(join(here, 'index.mjs'), 'utf8');
const paths = ["'./dist/patchwave.mjs'", "'./dist/patchwave.wasm'"];
let contents = source;
for (const path of paths) {
  if (source.split(path).length !== 2) {
    console.error(`build-dist: index.mjs should name ${path} once`);
    process.exit(1);
  }
  contents = contents.replace(path, path.replace('./dist/', './'));
}
const { outputFiles } = await esbuild.build({
  stdin: { contents, resolveDir: dist, sourcefile: '../index.mjs', loader: 'js' },
  bundle: true,
  minify: true,
  format: 'esm',
  target: 'es2022',
  external: ['node:*', 'draco3d'],
  banner: { js: '// Patchwave decoder, built from wasm/index.mjs by wasm/build-dist.mjs' },
  write: false,
  logLevel: 'warning',
});
writeFileSync(join(dist, 'index.mjs'), outputFiles[0].contents);
