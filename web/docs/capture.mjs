// Captures the viewer screenshots in web/docs/ from the sample bundle: at base level
// (depth 0) and at full detail (patch colours on).
//   node web/docs/capture.mjs [BUNDLE.pwb]   (default: build/sample/sample.pwb, made by
//   server/make-sample.sh; needs the wasm module and Debian's chromium)
import { existsSync } from 'node:fs';
import { dirname, join, basename } from 'node:path';
import { fileURLToPath } from 'node:url';
import { startServer, launchBrowser, sampleBundle } from '../../tests/e2e/support.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const repo = join(here, '../..');
let bundle = process.argv[2] ?? join(repo, 'build/sample/sample.pwb');
if (!existsSync(bundle)) bundle = sampleBundle(dirname(bundle));
const { server, url } = await startServer({ models: dirname(bundle) });
const browser = await launchBrowser();
try {
  for (const [name, query, ready] of [
    ['viewer-base.png', 'depth=0', 'm.stats.depth === 0 && m.stats.firstRenderMs > 0'],
    ['viewer-full.png', 'threshold=0', 'm.stats.fullDetailMs > 0'],
  ]) {
    const page = await browser.newPage({ viewport: { width: 560, height: 420 } });
    await page.goto(`${url}?${query}&src=models/${basename(bundle)}`);
    await page.waitForFunction(`(() => { const m = document.querySelector('patchwave-viewer')?.model; return m && ${ready}; })()`, null, { timeout: 30_000 });
    // Full detail with one colour a patch, so the patches show.
    if (name === 'viewer-full.png') await page.locator('patchwave-viewer input[name=colors]').check();
    await page.waitForTimeout(600);  // the last morph, and a HUD refresh
    await page.locator('patchwave-viewer').screenshot({ path: join(here, name) });
    console.log(`${join('web/docs', name)}`);
    await page.close();
  }
} finally {
  await browser.close();
  server.close();
}
