// What the user sees of real models: at the page's default view, once idle, the surface
// matches the full-detail render; zoomed onto a part, that part refines further; a lazy
// element fetches nothing until it is scrolled into view. Horse, venus (stored z-up) and
// bunny from ../shared/data are tagged [shared]: registered only when it is there.
//   PATCHWAVE_BIN=build/bin/patchwave node --test tests/e2e/views.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { writeFileSync } from 'node:fs';
import { repo, sampleBundle, bundleInfo, startServer, launchBrowser, newPage, waitFor, stats } from './support.mjs';
import { haveSharedData, sharedBundle, compareWithFullDetail, openIdle, idleInPage } from './views.mjs';

// Encoded once into build/models (kept: remeshing takes tens of seconds a model).
const dir = join(repo, 'build/models');
const MODELS = [
  { name: 'sample', query: '' },
  ...(haveSharedData ? [{ name: 'horse', query: '' }, { name: 'venus', query: 'up=z' }, { name: 'bunny', query: '' }] : []),
];
let browser, server;

before(async () => {
  for (const m of MODELS) m.file = m.name === 'sample' ? sampleBundle(dir) : sharedBundle(m.name, dir);
  browser = await launchBrowser();
  server = await startServer({ models: dir });
});

after(async () => {
  await browser?.close();
  server?.server.close();
});

const src = (m) => `models/${m.file.split('/').pop()}`;
const tag = (m) => (m.name === 'sample' ? '' : '[shared] ');

for (const m of MODELS) {
  test(`${tag(m)}${m.name}: at the default view, once idle, at most 1 % of the model's pixels differ from full detail, ` +
    'from fewer bytes than the whole and none for streams facing away', async () => {
    const info = bundleInfo(m.file);
    const { idle, full, difference, pages } = await compareWithFullDetail(browser, server.url, src(m), { query: m.query });
    const s = await stats(pages[0]);
    const f = idle.figures;
    console.log(`${m.name}: idle after ${f.bytes} of ${f.fileSize} bytes (${((100 * f.bytes) / f.fileSize).toFixed(1)} %), ` +
      `${(100 * difference.share).toFixed(2)} % of ${difference.model} pixels differ from full detail; first render after ` +
      `${f.firstRenderBytes} bytes, ${f.firstFaces} triangles; ${s.culled.length} of ${s.streams.length} streams culled; ` +
      `longest handler ${f.longestHandlerMs.toFixed(1)} ms (${Object.entries(f.handlers).map(([k, v]) => `${k} ${v.toFixed(1)}`).join(', ')})`);
    assert.ok(difference.model > 1000, `the model is on screen (${difference.model} pixels)`);
    assert.ok(difference.share <= 0.01, `${(100 * difference.share).toFixed(2)} % of the model's pixels differ`);
    assert.ok(f.bytes < f.fileSize, `${f.bytes} of ${f.fileSize} bytes`);
    assert.equal(full.figures.bytes, full.figures.fileSize, 'full detail fetched everything');
    assert.equal(f.firstFaces, info.base_faces, 'the first render draws the base faces');
    // Streams the view culls (outside it, or facing away) were not asked for. (Hidden ones
    // are found on a surface drawn: one may have had a request before.)
    for (const id of s.culledByView) assert.ok(!s.requestLog.some((r) => r.stream === id), `${id} culled, not requested`);
    for (const p of pages) await p.close();
  });
}

// The camera moved to a quarter of its distance, towards the surface point under the
// screen's centre (or near it).
async function zoomOntoSurface(page) {
  return page.evaluate(async () => {
    const el = document.querySelector('patchwave-viewer');
    const { Raycaster, Vector2 } = await import('three');
    const ray = new Raycaster();
    for (const [x, y] of [[0, 0], [0, 0.2], [0.2, 0], [-0.2, 0], [0, -0.2]]) {
      ray.setFromCamera(new Vector2(x, y), el.camera);
      const hit = ray.intersectObject(el.model, false)[0];
      if (!hit) continue;
      const patch = el.model.patchAt(hit);
      el.controls.target.copy(hit.point);
      el.camera.position.lerp(hit.point, 0.75);
      el.controls.update();
      el.invalidate();
      return patch;
    }
    return -1;
  });
}

for (const m of MODELS.filter((x) => x.name === 'sample' || x.name === 'horse')) {
  test(`${tag(m)}${m.name}: zoomed onto one part, that part's patches refine further`, async () => {
    const page = await newPage(browser);
    await openIdle(page, server.url, src(m), m.query);
    const far = await stats(page);
    const patch = await zoomOntoSurface(page);
    assert.ok(patch >= 0, 'the ray met the surface');
    await page.waitForTimeout(300);
    await page.waitForFunction(idleInPage, null, { timeout: 120_000, polling: 100 });
    const near = await stats(page);
    const bytesOf = (s, p) => s.streams.filter((st) => st.patches.includes(p)).reduce((n, st) => n + st.received, 0);
    const whole = far.streams.filter((st) => st.patches.includes(patch)).every((st) => st.received === st.length);
    console.log(`${m.name}: patch ${patch} under the zoom: ${bytesOf(far, patch)} -> ${bytesOf(near, patch)} bytes; ` +
      `model ${far.bytesLoaded} -> ${near.bytesLoaded} of ${far.fileSize}`);
    assert.ok(whole || bytesOf(near, patch) > bytesOf(far, patch), 'the part under the zoom got more of its streams');
    assert.ok(near.bytesLoaded > far.bytesLoaded);
    assert.deepEqual(page.problems, []);
    await page.close();
  });
}

test('triangles on screen grow with the bytes, from the base faces to the finest level', async () => {
  const m = MODELS.at(-1);
  const info = bundleInfo(m.file);
  const page = await newPage(browser);
  await openIdle(page, server.url, src(m), `threshold=0${m.query ? `&${m.query}` : ''}`);
  const { history } = await stats(page);
  assert.equal(history[0].faces, info.base_faces);
  assert.equal(history.at(-1).faces, info.base_faces * 4 ** info.levels);
  for (let i = 1; i < history.length; i++) {
    assert.ok(history[i].bytes >= history[i - 1].bytes);
    assert.ok(history[i].faces >= history[i - 1].faces, history.map((h) => `${h.bytes}:${h.faces}`).join(' '));
  }
  console.log(`${m.name}: triangles by bytes: ${history.map((h) => `${h.bytes}:${h.faces}`).join(' ')}`);
  await page.close();
});

test('lazy loading: nothing is fetched until the element is scrolled into view; eager loads at once', async () => {
  const page = `<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,"><script type="importmap">
    { "imports": { "three": "/three/build/three.module.js", "three/addons/": "/three/examples/jsm/" } }</script>
    <script type="module" src="/patchwave-viewer.js"></script><div style="height: 3000px">above the fold</div>
    <patchwave-viewer src="sample.pwb" LOADING wasm-path="/wasm/" decoder-path="/three/examples/jsm/libs/draco/"
      style="height: 300px"></patchwave-viewer>`;
  for (const [name, loading] of [['lazy.html', ''], ['eager.html', 'loading="eager"']]) writeFileSync(join(dir, name), page.replace('LOADING', loading));
  const { log } = server;
  const fetched = (from) => log.slice(from).filter((l) => l.url.startsWith('/models/sample') || l.url.startsWith('/wasm/'));
  const lazy = await newPage(browser);
  let from = log.length;
  await lazy.goto(`${server.url}models/lazy.html`);
  await lazy.waitForFunction(() => customElements.get('patchwave-viewer') && document.querySelector('patchwave-viewer').renderer);
  await lazy.waitForTimeout(1500);
  assert.deepEqual(fetched(from), [], 'nothing fetched below the fold');
  assert.equal(await lazy.evaluate(() => !!document.querySelector('patchwave-viewer').model), false, 'no model opened');
  await lazy.locator('patchwave-viewer').scrollIntoViewIfNeeded();
  await waitFor(lazy, idleInPage, null, 60_000);
  assert.ok(fetched(from).some((l) => l.url.startsWith('/models/sample')), 'fetched once in view');
  assert.deepEqual(lazy.problems, []);
  await lazy.close();
  const eager = await newPage(browser);
  from = log.length;
  await eager.goto(`${server.url}models/eager.html`);
  await waitFor(eager, idleInPage, null, 60_000);
  assert.ok(fetched(from).some((l) => l.url.startsWith('/models/sample')), 'eager: fetched below the fold');
  await eager.close();
});

test('embedding as <model-viewer>: camera-orbit, alt, keyboard orbit and zoom, reveal by interaction, toBlob', async () => {
  const page = await newPage(browser);
  const m = MODELS[0];
  await openIdle(page, server.url, src(m), 'camera-orbit=90deg+60deg+200%25&alt=A+bunny&poster=data:image/gif;base64,R0lGODlhAQABAAAAACw=&reveal=interaction');
  const read = () => page.evaluate(() => {
    const el = document.querySelector('patchwave-viewer');
    const o = el.getCameraOrbit();
    const { radius } = el.sphere;
    const half = Math.min(el.camera.fov * Math.PI / 360, Math.atan(Math.tan(el.camera.fov * Math.PI / 360) * el.camera.aspect));
    return { theta: o.theta, phi: o.phi, radius: o.radius, framing: radius / Math.sin(half),
      label: el.canvas.getAttribute('aria-label'), poster: !el.poster.classList.contains('hidden') };
  });
  const a = await read();
  assert.ok(Math.abs(a.theta - Math.PI / 2) < 1e-6 && Math.abs(a.phi - Math.PI / 3) < 1e-6, JSON.stringify(a));
  assert.ok(Math.abs(a.radius / a.framing - 2) < 1e-6, 'the radius in % of the distance that frames the bounding sphere');
  assert.equal(a.label, 'A bunny');
  assert.equal(a.poster, true, 'reveal="interaction": the poster stays after the first render');
  await page.locator('patchwave-viewer canvas').focus();
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.press('+');
  const b = await read();
  assert.ok(b.theta < a.theta - 0.1, 'an arrow orbits');
  assert.ok(b.radius < a.radius * 0.95, '+ zooms in');
  assert.equal(b.poster, false, 'the poster went at the first interaction');
  const blob = await page.evaluate(async () => {
    const x = await document.querySelector('patchwave-viewer').toBlob();
    return { type: x.type, size: x.size };
  });
  assert.equal(blob.type, 'image/png');
  assert.ok(blob.size > 1000);
  assert.deepEqual(page.problems, []);
  await page.close();
});
