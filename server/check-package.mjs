// Run by `npm pack` (prepack): the package's WebAssembly module must be built, or the
// tarball would lack it without a word.
import { existsSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = join(dirname(fileURLToPath(import.meta.url)), '..');
const missing = ['wasm/dist/patchwave.wasm', 'wasm/dist/index.mjs'].filter((f) => !existsSync(join(repo, f)));
if (missing.length) {
  console.error(`npm pack: ${missing.join(', ')} missing: run bash .ci/build wasm first`);
  process.exit(1);
}
