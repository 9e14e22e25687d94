// Browser tests of the exact tail (codec/bundle/FORMAT.md): the viewer fetches it last,
// switches to the exact mesh when asked or when the view needs more than the remesh
// holds, renders it (one colour, no region of interest), and goes back to the streams.
//   PATCHWAVE_BIN=build/bin/patchwave node --test tests/e2e/*.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { createServer } from 'node:http';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createViewerServer } from '../../server/viewer.mjs';
import { repo, nativeTool, bundleInfo, corruptCopy, startServer, launchBrowser, newPage, waitFor, modelPixels, stats } from './support.mjs';

let dir, tail, only, browser;
const servers = [];

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'patchwave-e2e-exact-'));
  const bunny = join(dir, 'bunny.obj');
  execFileSync('node', [join(repo, 'server/sample.mjs'), bunny], { stdio: 'pipe' });
  // The sample's remesh, 3000 bytes of it in front of the bunny itself through Draco.
  execFileSync(nativeTool(), ['encode', bunny, '-o', join(dir, 'tail.pwb'), '--base-faces', '200', '--levels', '4',
    '--exact', '--bytes', '3000'], { stdio: 'pipe' });
  // What the encoder makes of the small bunny by itself: the exact mesh alone.
  execFileSync(nativeTool(), ['encode', bunny, '-o', join(dir, 'only.pwb'), '--base-faces', '200', '--levels', '4'], { stdio: 'pipe' });
  tail = bundleInfo(join(dir, 'tail.pwb'));
  only = bundleInfo(join(dir, 'only.pwb'));
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  for (const s of servers) s.server.close();
  rmSync(dir, { recursive: true, force: true });
});

async function open(query, options = {}) {
  const s = await startServer({ models: dir, ...options });
  servers.push(s);
  const page = await newPage(browser);
  await page.goto(`${s.url}?${query}`);
  return { page, log: s.log };
}

const exactShown = () => document.querySelector('patchwave-viewer')?.model?.exactShown === true;

// What the page shows: faces drawn, one colour or several (each vertex's patch's entry
// in the material's palette), the HUD's surface line.
function shown(page) {
  return page.evaluate(() => {
    const el = document.querySelector('patchwave-viewer');
    const m = el.model;
    const g = m.geometry;
    const colours = new Set();
    const ids = g.getAttribute('patchId').array;
    const c = m.material.palette.value.image.data;
    for (let v = 0; v < m.shownVertices; v++) colours.add(`${c[4 * ids[v]]},${c[4 * ids[v] + 1]},${c[4 * ids[v] + 2]}`);
    const hud = el.shadowRoot.querySelector('.hud').textContent;
    const toggle = el.shadowRoot.querySelector('input[name=exact]');
    return {
      faces: g.drawRange.count / 3, vertices: m.shownVertices, colours: colours.size,
      surface: /surface\s+(.*)/.exec(hud)?.[1], roi: [...m.roi], toggleHidden: toggle.parentElement.hidden, toggleChecked: toggle.checked,
    };
  });
}

test('asked for, the viewer fetches the exact tail last and renders the exact mesh; asked away, the streams return', async () => {
  const { page, log } = await open('exact=always&src=models/tail.pwb');
  await waitFor(page, exactShown);
  await waitFor(page, () => document.querySelector('patchwave-viewer').model.stats.fullDetailMs > 0);
  await page.waitForTimeout(200);
  const tailChunk = tail.chunks.at(-1);
  assert.equal(tailChunk.kind, 'exact');
  const s = await stats(page);
  let view = await shown(page);
  assert.deepEqual(page.problems, []);
  // The input's own mesh: its faces and vertices, one colour, no patches to pick.
  assert.equal(view.faces, tail.exact.faces);
  assert.equal(view.vertices, tail.exact.vertices);
  assert.equal(view.colours, 1);
  assert.match(view.surface, /^exact \(14-bit Draco of the input\)/);
  assert.equal(view.toggleHidden, false);
  assert.equal(view.toggleChecked, true);
  const pixels = await modelPixels(page);
  assert.ok(pixels.inside > 0.2 * pixels.total, `${pixels.inside} of ${pixels.total} pixels drawn`);
  assert.equal(pixels.corner, 0);
  assert.equal(s.history.at(-1).faces, tail.exact.faces);
  // Its bytes came in range requests that lie in the tail, after the base (first render).
  const requests = log.filter((l) => l.url.startsWith('/models/tail.pwb'));
  for (const r of requests) assert.equal(r.status, 206, JSON.stringify(r));
  const tailRequests = s.requestLog.filter((r) => r.stream === 'exact');
  assert.ok(tailRequests.length >= 1);
  for (const r of tailRequests) assert.ok(r.start >= tailChunk.offset && r.end === tail.file_size, JSON.stringify(r));
  assert.equal(s.bytesLoaded <= tail.file_size, true);
  // The region of interest is off: a click picks nothing.
  const box = await page.locator('patchwave-viewer').boundingBox();
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  assert.deepEqual((await shown(page)).roi, []);

  // Back to the streams: the remesh at its finest level, colours per patch again possible.
  const idleAtOnce = await page.evaluate(() => {
    const el = document.querySelector('patchwave-viewer');
    el.setAttribute('exact', 'never');
    return el.model.idle;
  });
  assert.equal(idleAtOnce, false, 'not idle while the streams\' surface is on its way');
  await waitFor(page, () => {
    const m = document.querySelector('patchwave-viewer').model;
    return !m.exactShown && m.stats.faces === m.index.baseFaces * 4 ** m.index.levels && !m.morph;
  });
  view = await shown(page);
  assert.equal(view.faces, tail.base_faces * 4 ** tail.levels);
  assert.match(view.surface, /^streams \(exact tail not shown\)/);
  // And to the exact mesh again, from the bytes already here: no request more.
  const before = (await stats(page)).requests;
  await page.evaluate(() => document.querySelector('patchwave-viewer').model.setExact(true));
  await waitFor(page, exactShown);
  assert.equal((await stats(page)).requests, before);
  assert.equal((await shown(page)).faces, tail.exact.faces);
  assert.deepEqual(page.problems, []);
  console.log(`exact tail: ${tailChunk.length} bytes after ${tailChunk.offset} of streams, base and index; ` +
    `${tail.exact.faces} faces shown after ${s.fullDetailMs.toFixed(0)} ms`);
  await page.close();
});

test('auto: the tail comes once every stream is in and the view still needs more; never: it does not', async () => {
  // Threshold 0: every error shows, the remesh's too.
  const auto = await open('threshold=0&src=models/tail.pwb');
  await waitFor(auto.page, exactShown);
  await waitFor(auto.page, () => document.querySelector('patchwave-viewer').model.stats.fullDetailMs > 0);
  const s = await stats(auto.page);
  // Every stream came whole, and every request for one before the tail was asked for.
  const firstTail = s.requestLog.findIndex((r) => r.stream === 'exact');
  assert.ok(firstTail > 0);
  for (const st of s.streams) if (!s.culled.includes(st.id)) assert.equal(st.received, st.length, `${st.id} whole`);
  const lastStream = s.requestLog.findLastIndex((r) => r.stream && r.stream !== 'exact');
  assert.ok(lastStream < firstTail, JSON.stringify(s.requestLog));
  const tailChunk = tail.chunks.at(-1);
  assert.equal(s.requestLog.filter((r) => r.stream === 'exact').at(-1).end, tailChunk.offset + tailChunk.length);
  assert.deepEqual(auto.page.problems, []);
  await auto.page.close();

  // Never: the streams' surface is complete and the tail's bytes are not fetched.
  const never = await open('threshold=0&exact=never&src=models/tail.pwb');
  await waitFor(never.page, () => document.querySelector('patchwave-viewer').model.stats.fullDetailMs > 0);
  await never.page.waitForTimeout(300);
  const n = await stats(never.page);
  assert.equal(await never.page.evaluate(() => document.querySelector('patchwave-viewer').model.exactShown), false);
  assert.equal(n.requestLog.filter((r) => r.stream === 'exact').length, 0);
  assert.ok(n.bytesLoaded <= tail.chunks.at(-1).offset + 2048, `${n.bytesLoaded} bytes`);
  assert.equal(n.faces, tail.base_faces * 4 ** tail.levels);
  await never.page.close();

  // Auto at a threshold the remesh meets: complete without the tail.
  const far = await open('threshold=1000&src=models/tail.pwb');
  await waitFor(far.page, () => document.querySelector('patchwave-viewer').model.stats.fullDetailMs > 0);
  const f = await stats(far.page);
  assert.equal(f.requestLog.filter((r) => r.stream === 'exact').length, 0);
  assert.equal(await far.page.evaluate(() => document.querySelector('patchwave-viewer').model.exactShown), false);
  await far.page.close();
});

test('a damaged exact tail costs only the tail: a message, and the streams come instead', async () => {
  corruptCopy(join(dir, 'tail.pwb'), join(dir, 'damaged.pwb'), [tail.exact.chunk]);
  const { page } = await open('exact=always&src=models/damaged.pwb');
  await waitFor(page, () => document.querySelector('patchwave-viewer').model.exactFailed);
  await waitFor(page, () => document.querySelector('patchwave-viewer').model.idle);
  const s = await stats(page);
  const view = await shown(page);
  assert.deepEqual(s.errors.map((e) => e.stream), ['exact']);
  assert.match(s.errors[0].message, /CRC/);
  assert.equal(s.exact, false);
  assert.match(view.surface, /^streams \(exact tail not shown\)/);
  assert.equal(view.toggleChecked, false);
  // The streams the view wants came after all, and are drawn at the finest depth.
  for (const st of s.streams) if (!s.culled.includes(st.id)) assert.ok(st.received > 0, `${st.id} fetched`);
  assert.equal(view.faces, tail.base_faces * 4 ** tail.levels);
  const messages = await page.evaluate(() => document.querySelector('patchwave-viewer').shadowRoot.querySelector('.messages').textContent);
  assert.match(messages, /exact tail: .*CRC.*the streams' surface stays/);
  assert.deepEqual(page.problems, []);
  await page.close();
});

test('an exact-only bundle is the exact mesh at its first render', async () => {
  assert.equal(only.exact.kind, 'base');
  const { page } = await open('src=models/only.pwb');
  await waitFor(page, () => document.querySelector('patchwave-viewer').model.stats.fullDetailMs > 0);
  await page.waitForTimeout(300);  // a frame or two to draw it
  const view = await shown(page);
  const s = await stats(page);
  assert.equal(s.levels, 0);
  assert.equal(view.faces, only.exact.faces);
  assert.match(view.surface, /^exact \(14-bit Draco of the input\)/);
  assert.equal(view.toggleHidden, true);
  assert.equal(s.bytesLoaded, only.file_size);
  const pixels = await modelPixels(page);
  assert.ok(pixels.inside > 0.2 * pixels.total, `${pixels.inside} of ${pixels.total} pixels drawn`);
  assert.deepEqual(page.problems, []);
  await page.close();
});

test('a server that ignores Range: the tail comes with the one response, and is shown when asked', async () => {
  const { page, log } = await open('exact=always&src=models/tail.pwb', { ranges: false });
  await waitFor(page, exactShown);
  const requests = log.filter((l) => l.url.startsWith('/models/tail.pwb'));
  assert.equal(requests.length, 1, JSON.stringify(requests));
  assert.equal(requests[0].status, 200);
  assert.equal((await shown(page)).faces, tail.exact.faces);
  assert.deepEqual(page.problems, []);
  await page.close();
});

// A server that ignores Range and holds the last bytes of the bundle (the exact tail)
// back until `release()`: the one response ends after every surface is shown.
async function tailHeldBack(file, tailOffset) {
  const viewer = createViewerServer({ models: dir, ranges: true, log: () => {} });
  const serveFile = viewer.listeners('request')[0];
  const bytes = readFileSync(file);
  let release;
  const released = new Promise((resolve) => { release = resolve; });
  const server = createServer((req, res) => {
    if (!req.url.startsWith('/models/held.pwb')) return serveFile(req, res);
    res.writeHead(200, { 'Content-Type': 'application/octet-stream', 'Content-Length': bytes.length });
    res.write(bytes.subarray(0, tailOffset));
    released.then(() => res.end(bytes.subarray(tailOffset)));
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  servers.push({ server });
  return { url: `http://127.0.0.1:${server.address().port}/`, release };
}

test('without Range, a response that ends after the last surface still ends in complete, with the tail if wanted', async () => {
  for (const [threshold, wanted] of [[1000, false], [0, true]]) {
    const { url, release } = await tailHeldBack(join(dir, 'tail.pwb'), tail.chunks[tail.exact.chunk].offset);
    const page = await newPage(browser);
    await page.goto(`${url}?threshold=${threshold}&src=models/held.pwb`);
    // Every byte before the tail fed, decoded and shown: then the rest of the response.
    await waitFor(page, () => {
      const m = document.querySelector('patchwave-viewer')?.model;
      return !!m?.surface && !m.morph && m.channel.upToDate(m.surface) && m.stats.depth === m.stats.levels;
    });
    release();
    await waitFor(page, () => document.querySelector('patchwave-viewer').model.stats.fullDetailMs > 0, undefined, 10_000);
    const s = await stats(page);
    assert.equal(s.bytesLoaded, tail.file_size);
    assert.equal(s.exact, wanted, `threshold ${threshold}`);
    assert.equal(s.faces, wanted ? tail.exact.faces : tail.base_faces * 4 ** tail.levels);
    assert.deepEqual(page.problems, []);
    await page.close();
  }
});

test('an exact attribute the viewer does not take falls back to auto, with a warning, and the model still renders', async () => {
  const s = await startServer({ models: dir });
  servers.push(s);
  const page = await newPage(browser);
  const warnings = [];
  page.on('console', (m) => { if (m.type() === 'warning') warnings.push(m.text()); });
  await page.goto(`${s.url}?exact=sometimes&src=models/tail.pwb`);
  await waitFor(page, () => document.querySelector('patchwave-viewer')?.model?.stats?.fullDetailMs > 0);
  assert.equal(await page.evaluate(() => document.querySelector('patchwave-viewer').model.exactMode), 'auto');
  // Changed on a live model, the same.
  await page.evaluate(() => document.querySelector('patchwave-viewer').setAttribute('exact', 'often'));
  assert.equal(await page.evaluate(() => document.querySelector('patchwave-viewer').model.exactMode), 'auto');
  assert.equal(warnings.filter((w) => /exact="(sometimes|often)" is not a value it takes; using auto/.test(w)).length, 2, warnings.join('; '));
  assert.deepEqual(page.problems, []);
  await page.close();
});
