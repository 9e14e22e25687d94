// Captures the viewer screenshots in web/docs/:
//   viewer-base.png, viewer-full.png   the sample bundle at base level (depth 0) and at
//                                      full detail, one colour a patch;
//   strip-NAME.png                     a strip of three: the first render (the base's
//                                      faces), the page's default view once idle, and full
//                                      detail (?threshold=0), for the sample and, with
//                                      ../shared/data, the horse, venus and bunny.
//   node web/docs/capture.mjs [--models DIR]   (default build/models; needs the native
//   tool, the wasm module and Debian's chromium)
import { parseArgs } from 'node:util';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { writeFileSync } from 'node:fs';
import { repo, startServer, launchBrowser, sampleBundle } from '../../tests/e2e/support.mjs';
import { haveSharedData, sharedBundle, openIdle } from '../../tests/e2e/views.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const { values } = parseArgs({ options: { models: { type: 'string', default: join(repo, 'build/models') } } });
const sample = sampleBundle(values.models);
const models = [['sample', sample, ''], ...(haveSharedData
  ? [['horse', sharedBundle('horse', values.models), ''], ['venus', sharedBundle('venus', values.models), 'up=z'],
    ['bunny', sharedBundle('bunny', values.models), '']]
  : [])];
const { server, url } = await startServer({ models: values.models });
const browser = await launchBrowser();
const ready = (what) => `(() => { const m = document.querySelector('patchwave-viewer')?.model; return !!m && ${what}; })()`;
const shot = async (page) => (await page.locator('patchwave-viewer').screenshot()).toString('base64');

try {
  for (const [name, query, what] of [
    ['viewer-base.png', 'depth=0', 'm.stats.depth === 0 && m.stats.firstRenderMs > 0'],
    ['viewer-full.png', 'threshold=0', 'm.idle'],
  ]) {
    const page = await browser.newPage({ viewport: { width: 560, height: 420 } });
    await page.goto(`${url}?${query}&src=models/sample.pwb`);
    await page.waitForFunction(ready(what), null, { timeout: 60_000 });
    if (name === 'viewer-full.png') await page.locator('patchwave-viewer input[name=colors]').check();
    await page.waitForTimeout(600);  // the last morph, and a HUD refresh
    await page.locator('patchwave-viewer').screenshot({ path: join(here, name) });
    console.log(join('web/docs', name));
    await page.close();
  }
  for (const [name, file, extra] of models) {
    const src = `models/${file.split('/').pop()}`;
    const images = [];
    for (const query of ['depth=0', '', 'threshold=0']) {
      const page = await browser.newPage({ viewport: { width: 400, height: 300 } });
      await openIdle(page, url, src, [query, extra].filter(Boolean).join('&'));
      await page.evaluate(() => {
        for (const part of ['.tools', '.hud']) document.querySelector('patchwave-viewer').shadowRoot.querySelector(part).style.display = 'none';
      });
      await page.waitForTimeout(200);
      images.push(await shot(page));
      await page.close();
    }
    // The three side by side, drawn by the browser into one PNG.
    const page = await browser.newPage();
    const strip = await page.evaluate(async (pngs) => {
      const bitmaps = await Promise.all(pngs.map((b) => createImageBitmap(new Blob([Uint8Array.from(atob(b), (c) => c.charCodeAt(0))]))));
      const c = new OffscreenCanvas(bitmaps.reduce((w, b) => w + b.width, 0), bitmaps[0].height);
      const ctx = c.getContext('2d');
      bitmaps.reduce((x, b) => { ctx.drawImage(b, x, 0); return x + b.width; }, 0);
      const bytes = new Uint8Array(await (await c.convertToBlob({ type: 'image/png' })).arrayBuffer());
      let s = '';
      for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
      return btoa(s);
    }, images);
    writeFileSync(join(here, `strip-${name}.png`), Buffer.from(strip, 'base64'));
    console.log(join('web/docs', `strip-${name}.png`));
    await page.close();
  }
} finally {
  await browser.close();
  server.close();
}
