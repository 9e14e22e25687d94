// Browser tests of the viewer: headless Debian Chromium (playwright-core) against the
// development server, on the sample bundle of the main command.
//   PATCHWAVE_BIN=build/bin/patchwave node --test tests/e2e/*.test.mjs
// Prints: time and bytes to first render, time to full detail, longest main-thread task.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createStaticServer } from '../../server/static-server.mjs';
import {
  repo, sampleBundle, bundleInfo, corruptCopy, startServer, launchBrowser, newPage, waitFor, modelPixels, stats,
  checkWantedWhole, wantedLoaded,
} from './support.mjs';
import { canvasPixels, backgroundOf, pixelDifference } from './views.mjs';
import { DEFAULT_SETTINGS as settings } from '../../web/settings.js';

let dir, info, browser;
const servers = [];

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'patchwave-e2e-'));
  const sample = sampleBundle(dir);
  info = bundleInfo(sample);
  corruptCopy(sample, join(dir, 'corrupt.pwb'), info.patches.length > 1 ? [info.patches[0].chunk] : [info.patches[0].chunk]);
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  for (const s of servers) s.server.close();
  rmSync(dir, { recursive: true, force: true });
});

async function serve(options) {
  const s = await startServer({ models: dir, ...options });
  servers.push(s);
  return s;
}

const bundleRequests = (log, name) => log.filter((l) => l.url.startsWith(`/models/${name}`));

test('renders the sample, refines as chunks arrive, over 206 range responses', async () => {
  // 60 ms a response: the sample's 16 KB come in about 15 requests, and at 20 ms they all
  // arrived within the first surface's morph, so no surface between the base and the
  // finest showed (2 runs in 4).
  const delayMs = 60;
  const { url, log } = await serve({ delayMs });
  const page = await newPage(browser);
  await page.goto(`${url}?threshold=0&src=models/sample.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.stats.fullDetailMs > 0);
  // A few frames for the last morph to show.
  await page.waitForTimeout(300);
  const s = await stats(page);
  const pixels = await modelPixels(page);
  assert.deepEqual(page.problems, []);

  // Pixels differ from the background in the model's screen box, not in the corner.
  assert.ok(pixels.total > 1000, `screen box ${JSON.stringify(pixels.box)}`);
  assert.ok(pixels.inside > 0.2 * pixels.total, `${pixels.inside} of ${pixels.total} pixels in the box differ from the background`);
  assert.equal(pixels.corner, 0);

  // The triangle count grows with the bytes: base first, finest last.
  const faces = s.history.map((h) => h.faces);
  assert.equal(faces[0], info.base_faces);
  assert.equal(faces.at(-1), info.base_faces * 4 ** info.levels);
  for (let i = 1; i < s.history.length; i++) {
    assert.ok(s.history[i].faces >= s.history[i - 1].faces, `faces ${faces.join(' ')}`);
    assert.ok(s.history[i].bytes >= s.history[i - 1].bytes);
  }
  assert.ok(s.history[0].bytes < s.history.at(-1).bytes, 'refinement came with more bytes');
  assert.ok(s.history.length > 2 && faces.some((f) => f > faces[0] && f < faces.at(-1)),
    `patch by patch: surfaces between the base and the finest (${faces.join(' ')})`);
  // Everything in view came whole; streams facing away (normal cones) were not fetched.
  const culledBytes = checkWantedWhole(s, assert);

  // The bundle came in range requests only, all answered 206.
  const requests = bundleRequests(log, 'sample.pwb');
  assert.ok(requests.length >= 2, JSON.stringify(requests));
  for (const r of requests) assert.equal(r.status, 206, JSON.stringify(r));

  // Long tasks while streaming: from the first request to full detail.
  const during = s.longTasks.filter((t) => t.start + t.duration >= s.started && t.start <= s.started + s.fullDetailMs);
  const longest = Math.max(0, ...during.map((t) => t.duration));
  console.log(`first render ${s.firstRenderMs.toFixed(0)} ms (decoder worker ready after ${s.workerReadyMs.toFixed(0)} ms) after ${s.firstRenderBytes} of ${info.file_size} bytes ` +
    `(${((100 * s.firstRenderBytes) / info.file_size).toFixed(1)} %); full detail ${s.fullDetailMs.toFixed(0)} ms; ` +
    `${requests.length} range requests; longest main-thread task ${longest.toFixed(0)} ms ` +
    `(${during.length} tasks over 50 ms while streaming; ${info.patches.length} patches, ${(info.seams ?? []).length} seams, ` +
    `${s.culled.length} streams culled (${culledBytes} bytes not fetched); the viewer's own longest handler ` +
    `${s.longestScriptMs.toFixed(1)} ms, longest render call ${s.longestRenderMs.toFixed(1)} ms: the rest is Chromium ` +
    `waiting for its software GL at frame commits); server delay ${delayMs} ms a bundle response`);
  // The first render needs the header, index and base only: what the first request (the
  // index guess) or one more of at least minRequest bytes brings.
  const base = info.chunks.find((c) => c.kind === 'base');
  const firstNeed = Math.max(settings.indexGuess, base.offset + base.length + settings.minRequest);
  assert.ok(s.firstRenderBytes <= firstNeed, `first render after ${s.firstRenderBytes} bytes, base ends at ${base.offset + base.length}`);
  await page.close();
});

test('clicking the model makes its patch the region of interest and fetches only its streams', async () => {
  // Slow responses and one request at a time, so that most of the bundle is still to come at the click.
  const { url, log } = await serve({ delayMs: 150 });
  const page = await newPage(browser);
  await page.goto(`${url}?threshold=0&src=models/sample.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.stats.firstRenderMs > 0);
  const box = await page.locator('patchwave-viewer').boundingBox();
  const before = log.length;
  // Click near the middle until the ray meets the surface (the middle of the element can
  // fall between the bunny's ears or legs, depending on the frame it lands on).
  let roi = [];
  for (const [dx, dy] of [[0, 0], [0, 0.1], [0.1, 0], [-0.1, 0], [0, -0.1], [0.1, 0.1], [-0.1, 0.1], [0, 0.2]]) {
    await page.mouse.click(box.x + box.width * (0.5 + dx), box.y + box.height * (0.5 + dy));
    roi = await page.evaluate(() => [...document.querySelector('patchwave-viewer').model.roi]);
    if (roi.length > 0) break;
  }
  assert.equal(roi.length, 1, 'a patch is selected');
  await waitFor(page, () => document.querySelector('patchwave-viewer').model.stats.fullDetailMs > 0);
  const s = await stats(page);
  // Requests after the click until the ROI's streams were complete lie inside them.
  const mine = s.streams.filter((st) => st.patches.includes(roi[0]));
  const inside = (r) => mine.some((st) => r.start >= st.offset && r.end <= st.offset + st.length);
  const afterClick = s.requestLog.slice(s.roiRequestIndex).filter((r) => r.stream);
  assert.ok(afterClick.length > 0);
  const firstOther = afterClick.findIndex((r) => !inside(r));
  const roiDone = mine.every((st) => s.requestLog.some((r) => r.stream === st.id && r.end === st.offset + st.length));
  assert.ok(roiDone, 'the ROI streams were fetched to their ends');
  if (firstOther >= 0) {
    const lastMine = afterClick.findLastIndex((r) => inside(r));
    assert.ok(firstOther > lastMine, 'no other stream was fetched before the ROI was complete');
  }
  for (const l of log.slice(before).filter((l) => l.url.startsWith('/models/'))) assert.equal(l.status, 206);
  console.log(`ROI patch ${roi[0]} of ${info.patches.length}: ${afterClick.length} stream requests` +
    (info.patches.length === 1 ? ' (one-patch bundle: the ROI is the whole surface)' : ''));
  await page.close();
});

test('a server that ignores Range still renders: one 200 response read progressively', async () => {
  const { url, log } = await serve({ ranges: false });
  const page = await newPage(browser);
  await page.goto(`${url}?threshold=0&src=models/sample.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.stats.fullDetailMs > 0);
  await page.waitForTimeout(300);
  const s = await stats(page);
  const pixels = await modelPixels(page);
  assert.deepEqual(page.problems, []);
  assert.ok(pixels.inside > 0.2 * pixels.total);
  const requests = bundleRequests(log, 'sample.pwb');
  assert.equal(requests.length, 1, JSON.stringify(requests));
  assert.equal(requests[0].status, 200);
  assert.equal(s.faces, info.base_faces * 4 ** info.levels);
  assert.match(s.rangeMode, /whole file/);
});

test('a corrupted patch shows an error for that patch; the rest still refines', async () => {
  const { url } = await serve({});
  const page = await newPage(browser);
  await page.goto(`${url}?threshold=0&src=models/corrupt.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.errors.length > 0);
  await waitFor(page, () => document.querySelector('patchwave-viewer').model.stats.fullDetailMs > 0);
  const s = await stats(page);
  const text = await page.evaluate(() => document.querySelector('patchwave-viewer').shadowRoot.querySelector('.messages').textContent);
  assert.equal(s.errors.length, 1);
  assert.deepEqual(s.errors[0].patches, [0]);
  assert.match(text, /patch 0: .*(CRC|corrupt)/i);
  const pixels = await modelPixels(page);
  assert.ok(pixels.inside > 0.2 * pixels.total, 'the surface is still drawn');
  assert.equal(s.faces, info.base_faces * 4 ** info.levels, 'it still reaches the finest depth');
  if (info.patches.length > 1) {
    // Every other stream in view arrived whole.
    for (const st of s.streams.filter((x) => !x.patches.includes(0) && !s.culled.includes(x.id)))
      assert.equal(st.received, st.length, `${st.id} complete`);
  }
  await page.close();
});

test('turning away cancels the request in flight and fetches nothing; turning back resumes', async () => {
  const { url } = await serve({ delayMs: 400 });
  const page = await newPage(browser);
  // A threshold just above 0: every stream in view refines, and the view still culls
  // (threshold 0 is full detail, fetched in view or not).
  await page.goto(`${url}?threshold=0.01&src=models/sample.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.fetcher.inflight.size > 0);
  const turn = (away) => page.evaluate((away) => {
    const el = document.querySelector('patchwave-viewer');
    const { min, max } = el.model.index.box;
    const c = min.map((x, i) => (x + max[i]) / 2);
    el.turned ??= el.camera.position.toArray();
    const p = el.turned;
    // Away: the same place, looking the other way (the model behind the camera).
    el.controls.target.set(...(away ? p.map((x, i) => 2 * x - c[i]) : c));
    el.controls.update();
    el.invalidate();
  }, away);
  await turn(true);
  await page.waitForTimeout(1200);
  const away = await stats(page);
  assert.ok(away.aborted >= 1, 'the open request was cancelled');
  assert.equal(away.inFlight, 0);
  assert.ok(away.bytesLoaded < info.file_size);
  const requestsAway = away.requestLog.length;
  await page.waitForTimeout(600);
  assert.equal((await stats(page)).requestLog.length, requestsAway, 'nothing fetched while the model is out of view');
  await turn(false);
  await page.waitForTimeout(300);
  await waitFor(page, wantedLoaded);
  const back = await stats(page);
  checkWantedWhole(back, assert);
  assert.ok(back.bytesLoaded > away.bytesLoaded);
  assert.deepEqual(page.problems, []);
  console.log(`turned away: ${away.aborted} request(s) cancelled at ${away.bytesLoaded} of ${info.file_size} bytes; resumed to full detail`);
  await page.close();
});

test('view-dependent detail: at the default view refinement stops below the pixel threshold; closer, it goes on', async () => {
  const { url } = await serve({});
  const page = await newPage(browser);
  await page.goto(`${url}?src=models/sample.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.stats.fullDetailMs > 0);
  const far = await stats(page);
  await page.evaluate(() => {
    const el = document.querySelector('patchwave-viewer');
    el.camera.position.lerp(el.controls.target, 0.8);
    el.controls.update();
    el.invalidate();
  });
  await page.waitForFunction((n) => document.querySelector('patchwave-viewer').model.stats.bytesLoaded > n, far.bytesLoaded, { timeout: 20_000 });
  const near = await stats(page);
  console.log(`default view: ${far.bytesLoaded} of ${info.file_size} bytes needed; 5x closer: ${near.bytesLoaded} (pixel threshold 1.5)`);
  assert.ok(far.bytesLoaded < info.file_size);
  assert.ok(near.bytesLoaded > far.bytesLoaded);
  await page.close();
});

test('toggles: patch colours recolour the surface, wireframe draws edges', async () => {
  const { url } = await serve({});
  const page = await newPage(browser);
  await page.goto(`${url}?threshold=0&src=models/sample.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.stats.fullDetailMs > 0);
  // Colours are a palette entry a patch (no per-vertex colour on the main thread).
  const colours = () => page.evaluate(() => Array.from(document.querySelector('patchwave-viewer').model.material.palette.value.image.data.slice(0, 3)));
  const grey = await colours();
  const before = await canvasPixels(page);
  await page.locator('patchwave-viewer input[name=colors]').check();
  const coloured = await colours();
  assert.notDeepEqual(coloured, grey);
  await page.waitForTimeout(200);
  const recoloured = pixelDifference(before, await canvasPixels(page), await backgroundOf(page));
  assert.ok(recoloured.share > 0.5, `the surface took its patches' colours (${JSON.stringify(recoloured)})`);
  await page.locator('patchwave-viewer input[name=wireframe]').check();
  assert.equal(await page.evaluate(() => document.querySelector('patchwave-viewer').model.material.wireframe), true);
  await page.waitForTimeout(200);
  const pixels = await modelPixels(page);
  assert.ok(pixels.inside > 0.05 * pixels.total);
  await page.close();
});

test('the site from server/build-site.mjs works from a plain static folder', async () => {
  const site = join(dir, 'site');
  execFileSync(process.execPath, [join(repo, 'server/build-site.mjs'), site, join(dir, 'sample.pwb')], { stdio: 'pipe' });
  const server = createStaticServer({ root: site, log: () => {} });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  servers.push({ server });
  const page = await newPage(browser);
  await page.goto(`http://127.0.0.1:${server.address().port}/?threshold=0&src=models/sample.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.stats.fullDetailMs > 0);
  const s = await stats(page);
  assert.deepEqual(page.problems, []);
  checkWantedWhole(s, assert);
  await page.close();
});

test('errors: a missing bundle and a file that is not a bundle give clear messages', async () => {
  const { url } = await serve({});
  const page = await newPage(browser);
  const message = async (src) => {
    await page.goto(`${url}?src=${src}`);
    await page.waitForFunction(() => document.querySelector('patchwave-viewer')?.shadowRoot.querySelector('.messages').textContent.length > 0, null, { timeout: 20_000 });
    return page.evaluate(() => document.querySelector('patchwave-viewer').shadowRoot.querySelector('.messages').textContent);
  };
  assert.match(await message('models/missing.pwb'), /missing\.pwb: HTTP 404/);
  assert.match(await message('index.html'), /index\.html: (patchwave: )?not a Patchwave bundle/);
  await page.close();
});

test('PatchwaveLoader in a page of its own: two models, a worker each, disposed cleanly', async () => {
  const { url } = await serve({});
  const page = await newPage(browser);
  await page.goto(`${url}?src=models/sample.pwb`);
  const result = await page.evaluate(async () => {
    const { PatchwaveLoader } = await import('./patchwave-loader.js');
    const { Scene, PerspectiveCamera, WebGLRenderer } = await import('three');
    const loader = new PatchwaveLoader().setWasmPath('./wasm/').setDecoderPath('./three/examples/jsm/libs/draco/').setWorkerLimit(2);
    const models = await Promise.all([loader.loadAsync('models/sample.pwb'), loader.loadAsync('models/sample.pwb')]);
    const scene = new Scene();
    const camera = new PerspectiveCamera(40, 1, 0.01, 100);
    camera.position.set(0, 0.1, 0.5);
    const renderer = new WebGLRenderer({ canvas: document.createElement('canvas') });
    for (const m of models) scene.add(m);
    renderer.render(scene, camera);
    const workers = loader.workers.length;
    const faces = models.map((m) => m.stats.faces);
    for (const m of models) m.dispose();
    loader.dispose();
    renderer.dispose();
    return { workers, faces, after: loader.workers.length };
  });
  assert.equal(result.workers, 2);
  assert.ok(result.faces.every((f) => f >= info.base_faces), JSON.stringify(result));
  assert.equal(result.after, 0);
  assert.deepEqual(page.problems, []);
  await page.close();
});

// The largest per-frame move of any vertex drawn in two frames running while the sample
// streams in: the position drawn is mix(position0, position, morph), as the shader has it.
async function largestFrameJump(url, morphMs) {
  const page = await newPage(browser);
  await page.goto(`${url}?threshold=0&src=models/sample.pwb`);
  await page.waitForFunction(() => document.querySelector('patchwave-viewer')?.model, null, { polling: 5 });
  return page.evaluate((morphMs) => new Promise((resolve) => {
    const model = document.querySelector('patchwave-viewer').model;
    if (morphMs !== null) model.morphMs = morphMs;
    let prev = null, jump = 0;
    const drawn = () => {
      const g = model.geometry, m = model.surface;
      if (!m || !g.attributes.position0) return null;
      const p = g.attributes.position.array, p0 = g.attributes.position0.array, u = model.material.morph.value;
      const used = new Uint8Array(m.nested);
      for (let i = 0; i < 3 * m.faceCount; i++) if (m.indices[i] < m.nested) used[m.indices[i]] = 1;
      const at = new Float32Array(m.nested * 3);
      for (let i = 0; i < at.length; i++) at[i] = p0[i] + (p[i] - p0[i]) * u;
      return { at, used };
    };
    const tick = () => {
      const now = drawn();
      if (prev && now) {
        for (let v = 0; v < Math.min(prev.used.length, now.used.length); v++) {
          if (!prev.used[v] || !now.used[v]) continue;
          const i = 3 * v;
          jump = Math.max(jump, Math.hypot(now.at[i] - prev.at[i], now.at[i + 1] - prev.at[i + 1], now.at[i + 2] - prev.at[i + 2]));
        }
      }
      prev = now;
      if (model.stats.fullDetailMs) resolve({ jump, frames: model.history.length });
      else requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }), morphMs).finally(() => page.close());
}

test('geomorph: surfaces change over several frames, not at once', async () => {
  const { url } = await serve({ delayMs: 20 });
  // A long morph (2 s), so that the comparison does not hang on this machine's frame rate
  // (at 1 s a loaded machine's dropped frames brought it to 0.52 of the pop).
  const morphed = await largestFrameJump(url, 2000);
  const popped = await largestFrameJump(url, 0);
  const diagonal = Math.hypot(...info.bbox_max.map((x, i) => x - info.bbox_min[i]));
  console.log(`largest per-frame vertex move: ${(100 * morphed.jump / diagonal).toFixed(2)} % of the diagonal with ` +
    `2 s geomorph, ${(100 * popped.jump / diagonal).toFixed(2)} % without`);
  assert.ok(popped.jump > 0);
  assert.ok(morphed.jump < 0.5 * popped.jump, JSON.stringify({ morphed, popped }));
});

test('subdivision only: a stream set aside reverts its region to subdivision; back, the same detail returns', async () => {
  const { url } = await serve({});
  const page = await newPage(browser);
  await page.goto(`${url}?threshold=0&src=models/sample.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.stats.fullDetailMs > 0);
  const snapshot = () => page.evaluate(() => {
    const m = document.querySelector('patchwave-viewer').model;
    return { p: Array.from(m.geometry.attributes.position.array.slice(0, m.shownVertices * 3)), n: m.history.length };
  });
  const settled = async (n) => {
    await page.waitForFunction((n) => { const m = document.querySelector('patchwave-viewer').model; return m.history.length > n && m.idle; }, n);
    return snapshot();
  };
  const full = await snapshot();
  // A patch stream in view with details.
  const before = await stats(page);
  const target = before.streams.find((st) => st.id.startsWith('p') && !before.culled.includes(st.id) && st.received > 100).id;
  await page.evaluate((id) => document.querySelector('patchwave-viewer').model.setSubdivisionOnly([id]), target);
  const smooth = await settled(full.n);
  await page.evaluate(() => document.querySelector('patchwave-viewer').model.setSubdivisionOnly([]));
  const back = await settled(smooth.n);
  const moved = full.p.reduce((m, x, i) => Math.max(m, Math.abs(x - smooth.p[i])), 0);
  assert.ok(moved > 1e-4, `the details are gone (largest change ${moved})`);
  assert.deepEqual(back.p, full.p, 'the same surface as before');
  // The set-aside bytes were kept: nothing fetched again.
  checkWantedWhole(await stats(page), assert);
  await page.close();
});

test('request plan: header and index, then the base, then streams; a short first guess costs one request more, the base first once it is named', async () => {
  const { url, log } = await serve({});
  const page = await newPage(browser);
  const base = info.chunks[0];
  const indexEnd = base.offset;  // the base chunk follows the index
  const ranges = async (guess) => {
    const from = log.length;
    await page.goto(`${url}?threshold=0&guess=${guess}&src=models/sample.pwb`);
    await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.stats.fullDetailMs > 0);
    return log.slice(from).filter((l) => l.url.startsWith('/models/')).map((l) => l.range);
  };
  // The guess covers header and index: the next request is the rest of the base.
  const a = await ranges(indexEnd + 16);
  assert.deepEqual(a.slice(0, 2), [`0-${indexEnd + 15}`, `${indexEnd + 16}-${base.offset + base.length - 1}`]);
  // A guess shorter than the index but holding its mesh description (the base chunk's
  // length and CRC at index bytes 16-23): the base first, shown from Draco alone, then
  // the rest of the index.
  const b = await ranges(64);
  assert.deepEqual(b.slice(0, 3), ['0-63', `${base.offset}-${base.offset + base.length - 1}`, `64-${indexEnd - 1}`]);
  // Shorter still: the rest of the index, then the base.
  const c = await ranges(40);
  assert.deepEqual(c.slice(0, 3), ['0-39', `40-${indexEnd - 1}`, `${base.offset}-${base.offset + base.length - 1}`]);
  for (const r of [...a.slice(2), ...b.slice(3), ...c.slice(3)]) {
    const [start] = r.split('-').map(Number);
    assert.ok(start >= base.offset + base.length, `stream request ${r} after the base`);
  }
  await page.close();
});
