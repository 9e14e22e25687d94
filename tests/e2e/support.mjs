// Shared pieces of the browser tests: the sample bundle, servers with access logs, and
// a headless Chromium (Debian's, driven by playwright-core).
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createViewerServer, checkViewerFiles } from '../../server/viewer.mjs';

export const repo = join(dirname(fileURLToPath(import.meta.url)), '../..');
export const chromiumPath = process.env.PATCHWAVE_CHROMIUM ?? '/usr/bin/chromium';

export function nativeTool() {
  const bin = process.env.PATCHWAVE_BIN ?? join(repo, 'build/bin/patchwave');
  if (!existsSync(bin)) throw new Error(`${bin} is missing: run bash .ci/build native (or set PATCHWAVE_BIN)`);
  return bin;
}

// The sample bundle in `dir` (made once): what `bash .ci/main` serves.
export function sampleBundle(dir) {
  mkdirSync(dir, { recursive: true });
  const out = join(dir, 'sample.pwb');
  if (!existsSync(out)) execFileSync('bash', [join(repo, 'server/make-sample.sh'), out], { env: { ...process.env, PATCHWAVE_BIN: nativeTool() }, stdio: 'pipe' });
  return out;
}

export function bundleInfo(file) {
  return JSON.parse(execFileSync(nativeTool(), ['info', file, '--json'], { encoding: 'utf8' }));
}

// A copy of `file` with one byte flipped in the middle of each listed chunk's stream.
export function corruptCopy(file, out, chunks) {
  const bytes = readFileSync(file);
  const info = bundleInfo(file);
  for (const c of chunks) {
    const chunk = info.chunks[c];
    bytes[chunk.offset + Math.floor(chunk.length / 2)] ^= 0x5a;
  }
  writeFileSync(out, bytes);
}

// A viewer server on a free port; `log` collects parsed access-log lines.
export async function startServer({ models, ranges = true, delayMs = 0 }) {
  const missing = checkViewerFiles();
  if (missing.length) throw new Error(missing.join('; '));
  const log = [];
  const server = createViewerServer({
    // The delay stands for a slow network to the bundle; the page's own files come at once.
    models, ranges, delayMs: (path) => (path.startsWith('/models/') ? delayMs : 0),
    log: (line) => {
      const [time, method, url, status, sent, ...range] = line.split(' ');
      log.push({ time, method, url, status: Number(status), sent: Number(sent), range: range.join(' ') });
    },
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  return { server, log, url: `http://127.0.0.1:${server.address().port}/` };
}

export async function launchBrowser() {
  const { chromium } = await import('playwright-core');
  if (!existsSync(chromiumPath)) throw new Error(`${chromiumPath} is missing: apt-get install chromium (bash .ci/setup does)`);
  return chromium.launch({ executablePath: chromiumPath, headless: true, args: ['--disable-quic'] });
}

// A page that records long main-thread tasks from its start.
export async function newPage(browser, viewport = { width: 640, height: 480 }) {
  const page = await browser.newPage({ viewport });
  await page.addInitScript(() => {
    window.__longTasks = [];
    try {
      new PerformanceObserver((list) => {
        for (const e of list.getEntries()) window.__longTasks.push({ start: e.startTime, duration: e.duration });
      }).observe({ type: 'longtask', buffered: true });
    } catch { /* no longtask support */ }
  });
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.problems = problems;
  return page;
}

// Waits for the viewer's model to reach `what` ('base' | 'complete' | a function of stats).
export async function waitFor(page, predicate, arg, timeout = 30_000) {
  await page.waitForFunction(predicate, arg, { timeout, polling: 50 });
}

// Pixels that differ from the background inside the model's projected screen box.
export async function modelPixels(page) {
  return page.evaluate(() => {
    const el = document.querySelector('patchwave-viewer');
    const { model, camera, canvas } = el;
    const { min, max } = model.index.box;
    const corners = [];
    for (const x of [min[0], max[0]]) for (const y of [min[1], max[1]]) for (const z of [min[2], max[2]]) corners.push([x, y, z]);
    let x0 = 1, x1 = -1, y0 = 1, y1 = -1;
    const v = new camera.position.constructor();
    for (const c of corners) {
      v.set(...c).applyMatrix4(model.matrixWorld).project(camera);
      x0 = Math.min(x0, v.x); x1 = Math.max(x1, v.x); y0 = Math.min(y0, v.y); y1 = Math.max(y1, v.y);
    }
    const w = canvas.width, h = canvas.height;
    const box = {
      left: Math.max(0, Math.floor(((x0 + 1) / 2) * w)), right: Math.min(w, Math.ceil(((x1 + 1) / 2) * w)),
      top: Math.max(0, Math.floor(((1 - y1) / 2) * h)), bottom: Math.min(h, Math.ceil(((1 - y0) / 2) * h)),
    };
    const c2 = document.createElement('canvas');
    c2.width = w; c2.height = h;
    const ctx = c2.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    const data = ctx.getImageData(0, 0, w, h).data;
    const bg = el.scene.background;
    const hex = bg.getHex();  // sRGB, as drawn
    const ref = [(hex >> 16) & 255, (hex >> 8) & 255, hex & 255];
    const differs = (i) => Math.abs(data[i] - ref[0]) + Math.abs(data[i + 1] - ref[1]) + Math.abs(data[i + 2] - ref[2]) > 24;
    let inside = 0, total = 0, corner = 0;
    for (let y = box.top; y < box.bottom; y++) for (let x = box.left; x < box.right; x++) {
      total++;
      if (differs((y * w + x) * 4)) inside++;
    }
    for (let y = 0; y < 8; y++) for (let x = 0; x < 8; x++) if (differs((y * w + x) * 4)) corner++;
    return { inside, total, corner, box };
  });
}

export function stats(page) {
  return page.evaluate(() => {
    const el = document.querySelector('patchwave-viewer');
    const m = el.model;
    return {
      longestRenderMs: el.longestRenderMs ?? 0,
      ...m.stats, history: m.history, requestLog: m.requestLog, errors: m.errors,
      streams: m.streams.map((s) => ({ id: s.id, patches: s.patches, offset: s.offset, length: s.length, received: m.received(s.id) })),
      culled: m.culledStreams(),
      culledByView: m.culledByView(),
      longTasks: window.__longTasks,
    };
  });
}

// Every stream the view wants is whole: the culled ones (outside the view, facing away)
// are all that may be missing. Returns the bytes the culled streams still lack.
export function checkWantedWhole(s, assert) {
  let missing = 0;
  for (const st of s.streams) {
    if (s.culled.includes(st.id)) missing += st.length - st.received;
    else assert.equal(st.received, st.length, `${st.id} whole`);
  }
  assert.equal(s.bytesLoaded + missing, s.fileSize, 'each byte fetched once');
  return missing;
}

// The page's model has everything the current view wants.
export const wantedLoaded = () => {
  const m = document.querySelector('patchwave-viewer')?.model;
  return !!m && m.stats.firstRenderMs > 0 && m.index && !m.fetcher.inflight.size && m.ranked().length === 0 && !m.morph;
};
