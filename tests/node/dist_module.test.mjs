// The copy of the module pages load (wasm/dist/index.mjs: index.mjs minified by
// wasm/build-dist.mjs) exports what index.mjs exports, decodes the same surface and
// reports the same errors. The other tests use index.mjs itself.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as source from '../../wasm/index.mjs';
import * as shipped from '../../wasm/dist/index.mjs';
import { makeSemiRegular, runTool, tempDir } from './support.mjs';

const dir = tempDir();
let file;

before(() => {
  const mesh = makeSemiRegular(dir, 'sphere', { shape: 'sphere', levels: 3 });
  runTool('encode', mesh, '-o', join(dir, 'sphere.pwb'), '--max-patch-faces', '-1', '--min-patch-faces', '2');
  file = new Uint8Array(readFileSync(join(dir, 'sphere.pwb')));
});

async function decode(module, bytes) {
  const pw = await module.loadPatchwave();
  try {
    const bundle = await pw.decodeBundle(bytes);
    const g = bundle.geometry();
    const out = { positions: g.positions64.slice(), indices: g.indices.slice(), index: bundle.index, damaged: bundle.damaged };
    bundle.dispose();
    return out;
  } catch (error) {
    return { error: error.message };
  }
}

test('dist/index.mjs exports what index.mjs exports', () => {
  assert.deepEqual(Object.keys(shipped).sort(), Object.keys(source).sort());
});

test('dist/index.mjs decodes as index.mjs does, bit for bit, and fails with the same messages', async () => {
  const [a, b] = [await decode(source, file), await decode(shipped, file)];
  assert.ok(a.index.patches.length > 1, 'several patches');
  assert.deepEqual(b, a);
  const damaged = file.slice();
  damaged[a.index.chunks[1].offset + 3] ^= 1;
  const [ea, eb] = [await decode(source, damaged), await decode(shipped, damaged)];
  assert.match(ea.damaged[0].message, /CRC mismatch/);
  assert.deepEqual(eb, ea);
  const [ta, tb] = [await decode(source, file.slice(0, 40)), await decode(shipped, file.slice(0, 40))];
  assert.match(ta.error, /^patchwave: /);
  assert.deepEqual(tb, ta);
});
