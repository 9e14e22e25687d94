// The installable package: `npm pack` makes patchwave-<version>.tgz; a scratch project
// installs it (offline: three comes from this repository's node_modules), bundles a page
// with esbuild and serves it, and the model renders; the same installed package also
// works without a bundler, through an import map.
//   node --test tests/e2e/package.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { cpSync, mkdirSync, mkdtempSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createStaticServer } from '../../server/static-server.mjs';
import { repo, sampleBundle, launchBrowser, newPage, waitFor } from './support.mjs';

let dir, scratch, browser;
const servers = [];

const npm = (args, cwd) => execFileSync('npm', [...args, '--no-audit', '--no-fund', '--loglevel=error'], { cwd, encoding: 'utf8', stdio: 'pipe' });

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'patchwave-package-'));
  const packed = JSON.parse(npm(['pack', '--json', '--pack-destination', dir], repo))[0];
  scratch = join(dir, 'scratch');
  mkdirSync(scratch);
  writeFileSync(join(scratch, 'package.json'), JSON.stringify({
    name: 'scratch', private: true, type: 'module',
    dependencies: { patchwave: `file:${join(dir, packed.filename)}`, three: `file:${join(repo, 'node_modules/three')}` },
  }));
  npm(['install', '--offline', '--install-links'], scratch);
  mkdirSync(join(scratch, 'models'));
  cpSync(sampleBundle(dir), join(scratch, 'models/sample.pwb'));
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  for (const s of servers) s.close();
  rmSync(dir, { recursive: true, force: true });
});

async function serve(root) {
  const server = createStaticServer({ root, log: () => {} });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  servers.push(server);
  return `http://127.0.0.1:${server.address().port}/`;
}

// Opens `page` and waits for the model's first render and for it to be idle.
async function rendered(page, url) {
  await page.goto(url);
  try {
    await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.idle, null, 60_000);
  } catch (error) {
    const state = await page.evaluate(() => JSON.stringify(document.querySelector('patchwave-viewer')?.model?.stats ?? null));
    throw new Error(`${error.message}: ${page.problems.join("; ")}; model ${state}`, { cause: error });
  }
  return page.evaluate(() => {
    const { model } = document.querySelector('patchwave-viewer');
    return { faces: model.stats.faces, firstRender: model.history[0].faces, bytes: model.stats.bytesLoaded };
  });
}

test('npm pack makes the patchwave package: loader, element, worker, scheduler, the module and types', () => {
  const files = JSON.parse(npm(['pack', '--dry-run', '--json'], repo))[0].files.map((f) => f.path);
  for (const f of ['web/patchwave-loader.js', 'web/patchwave-viewer.js', 'web/patchwave-worker.js', 'web/scheduler.js',
    'web/index.d.ts', 'web/patchwave-viewer.d.ts', 'wasm/index.mjs', 'wasm/dist/patchwave.wasm', 'wasm/dist/index.mjs']) {
    assert.ok(files.includes(f), `${f} in the package`);
  }
  assert.ok(!files.some((f) => f.startsWith('tests/') || f.startsWith('codec/')), 'no sources or tests');
  const installed = readdirSync(join(scratch, 'node_modules/patchwave/web'));
  assert.ok(installed.includes('patchwave-viewer.js'));
});

test('a page bundled by esbuild from the installed package renders the model', async () => {
  const out = join(scratch, 'out');
  mkdirSync(out, { recursive: true });
  writeFileSync(join(scratch, 'main.js'), "import { PatchwaveLoader } from 'patchwave/loader';\nimport 'patchwave/viewer';\n" +
    'window.PatchwaveLoader = PatchwaveLoader;\n');
  execFileSync(join(repo, 'node_modules/.bin/esbuild'), ['main.js', '--bundle', '--format=esm', '--outfile=out/main.js', '--log-level=warning'],
    { cwd: scratch, stdio: 'pipe' });
  // What a bundle cannot hold: the decoder module and Draco's decoder, copied beside it.
  cpSync(join(scratch, 'node_modules/patchwave/wasm'), join(out, 'wasm'), { recursive: true });
  cpSync(join(scratch, 'node_modules/three/examples/jsm/libs/draco'), join(out, 'draco'), { recursive: true });
  cpSync(join(scratch, 'models'), join(out, 'models'), { recursive: true });
  writeFileSync(join(out, 'index.html'), '<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,"><script type="module" src="main.js"></script>' +
    '<patchwave-viewer src="models/sample.pwb" wasm-path="wasm/" decoder-path="draco/" style="height: 300px"></patchwave-viewer>');
  const page = await newPage(browser);
  const r = await rendered(page, await serve(out));
  assert.deepEqual(page.problems, []);
  assert.ok(r.faces > r.firstRender, JSON.stringify(r));
  // The worker came from the bundle (a Blob), the module from wasm-path.
  assert.equal(await page.evaluate(() => typeof window.PatchwaveLoader), 'function');
  await page.close();
});

test('the installed package works without a bundler, through an import map, with its default paths', async () => {
  writeFileSync(join(scratch, 'index.html'), '<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,"><script type="importmap">' +
    JSON.stringify({ imports: {
      three: './node_modules/three/build/three.module.js', 'three/addons/': './node_modules/three/examples/jsm/',
      'patchwave/viewer': './node_modules/patchwave/web/patchwave-viewer.js',
    } }) + '</script><script type="module">import "patchwave/viewer";</script>' +
    '<patchwave-viewer src="models/sample.pwb" style="height: 300px"></patchwave-viewer>');
  const page = await newPage(browser);
  const r = await rendered(page, await serve(scratch));
  assert.deepEqual(page.problems, []);
  assert.ok(r.faces > r.firstRender, JSON.stringify(r));
  await page.close();
});
