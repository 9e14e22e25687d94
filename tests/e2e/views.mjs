// What the user sees, measured: a model opened in the demo page at a given view, its
// canvas read back, compared with another render of it, and its streaming figures.
// Shared by the browser tests (tests/e2e/) and web/docs/measure.mjs.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { repo, nativeTool, sampleBundle, newPage } from './support.mjs';

// ../shared/data beside the repository (meshes the project may test on, never commit).
export const sharedData = join(repo, '../shared/data');
export const haveSharedData = existsSync(join(sharedData, 'README.md'));

// A bundle of `name` from ../shared/data, encoded with the encoder's defaults into `dir`
// (kept there: encoding a remeshed model takes tens of seconds). Re-encoded when the
// native tool is newer than the bundle.
export function sharedBundle(name, dir) {
  mkdirSync(dir, { recursive: true });
  const out = join(dir, `${name}.pwb`);
  const tool = nativeTool();
  if (!existsSync(out) || statSync(out).mtimeMs < statSync(tool).mtimeMs) {
    execFileSync(tool, ['encode', join(sharedData, `${name}.ply`), '-o', out], { stdio: 'pipe' });
  }
  return out;
}

// The models to measure: the sample, and with ../shared/data those named.
export function measuredModels(dir, shared = ['horse', 'venus', 'bunny']) {
  const models = [{ name: 'sample', file: sampleBundle(dir) }];
  if (haveSharedData) for (const name of shared) models.push({ name, file: sharedBundle(name, dir) });
  return models;
}

const viewerOf = () => document.querySelector('patchwave-viewer');

// The model in the page has settled: what the view wants has arrived and is shown.
export const idleInPage = () => {
  const m = document.querySelector('patchwave-viewer')?.model;
  if (!m || !m.stats.firstRenderMs) return false;
  return 'idle' in m ? m.idle : m.stats.fullDetailMs > 0;
};

// Opens the demo page on `src` with `query` ('' for the page's defaults) and waits until
// the model is idle (plus a few frames for the last morph and the HUD).
export async function openIdle(page, url, src, query = '', timeout = 120_000) {
  await page.goto(`${url}?${query ? `${query}&` : ''}src=${src}`);
  await page.waitForFunction(idleInPage, null, { timeout, polling: 100 });
  await page.waitForTimeout(400);
  await page.waitForFunction(idleInPage, null, { timeout, polling: 100 });
}

// The canvas as RGBA bytes (and its size).
export async function canvasPixels(page) {
  const { width, height, data } = await page.evaluate(() => {
    const { canvas } = document.querySelector('patchwave-viewer');
    const c = document.createElement('canvas');
    c.width = canvas.width;
    c.height = canvas.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    const pixels = ctx.getImageData(0, 0, c.width, c.height).data;
    let s = '';
    for (let i = 0; i < pixels.length; i += 0x8000) s += String.fromCharCode(...pixels.subarray(i, i + 0x8000));
    return { width: c.width, height: c.height, data: btoa(s) };
  });
  return { width, height, data: Buffer.from(data, 'base64') };
}

// The background colour the page clears to, as sRGB bytes.
export async function backgroundOf(page) {
  return page.evaluate(() => {
    const hex = document.querySelector('patchwave-viewer').scene.background.getHex();
    return [(hex >> 16) & 255, (hex >> 8) & 255, hex & 255];
  });
}

// Of the pixels where either render shows the model (differs from the background by
// more than `tolerance` in some channel), how many differ between the two by more.
export function pixelDifference(a, b, background, tolerance = 24) {
  if (a.width !== b.width || a.height !== b.height) throw new Error('renders of different sizes');
  const off = (d, i, ref) => Math.max(Math.abs(d[i] - ref[0]), Math.abs(d[i + 1] - ref[1]), Math.abs(d[i + 2] - ref[2]));
  let model = 0, differ = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (off(a.data, i, background) <= tolerance && off(b.data, i, background) <= tolerance) continue;
    model++;
    if (off(a.data, i, [b.data[i], b.data[i + 1], b.data[i + 2]]) > tolerance) differ++;
  }
  return { model, differ, share: model ? differ / model : 0 };
}

// The model's figures in the page: bytes, first render, triangles, handlers and tasks.
export async function modelFigures(page) {
  return page.evaluate(() => {
    const el = document.querySelector('patchwave-viewer');
    const m = el.model;
    const s = m.stats;
    const tasks = (window.__longTasks ?? []).filter((t) => t.start + t.duration >= s.started);
    return {
      bytes: s.bytesLoaded, fileSize: s.fileSize, firstRenderBytes: s.firstRenderBytes, firstRenderMs: s.firstRenderMs,
      firstFaces: m.history[0]?.faces ?? 0, faces: s.faces, history: m.history,
      longestHandlerMs: Math.max(s.longestScriptMs ?? 0, el.longestHandlerMs ?? 0),
      handlers: { ...s.handlerMs, frame: el.longestHandlerMs ?? 0, render: el.longestRenderMs ?? 0 },
      longestTaskMs: Math.max(0, ...tasks.map((t) => t.duration)), longTasks: tasks.length,
    };
  });
}

// The page's main-thread tasks while `run()` loads a model, from Chromium's trace: each
// RunTask of the renderer's main thread between the model's start and its first idle
// (performance marks 'patchwave:start' and 'patchwave:idle'), its wall time and its CPU
// time (the CPU time does not count the time the thread waited for a core: on a busy
// machine the wall time of any task grows). Also the longest CPU time of a callback into
// the viewer's own files (worker messages, fetches, observers, the morph's frames; the
// render loop's frame, which holds three.js's draw, is timed in the page instead).
// {longestMs, longestCpuMs, tasks, ownCpuMs, ownCall}.
// The viewer's own scripts, as the site serves them: every script but three.js and Draco.
const ownScript = (url) => /\.m?js$/.test(url) && !/three|draco|node_modules/.test(url);
export async function tracedTasks(browser, page, run) {
  await browser.startTracing(page, { categories: ['devtools.timeline', 'blink.user_timing', 'toplevel'] });
  await run();
  const events = JSON.parse((await browser.stopTracing()).toString()).traceEvents;
  const main = events.find((e) => e.name === 'thread_name' && e.args?.name === 'CrRendererMain' &&
    events.some((m) => m.pid === e.pid && m.name === 'patchwave:start'));
  if (!main) return { longestMs: 0, longestCpuMs: 0, tasks: 0, ownCpuMs: 0, ownCall: '' };
  const at = (name) => events.find((e) => e.pid === main.pid && e.name === name)?.ts;
  const start = at('patchwave:start'), end = at('patchwave:idle') ?? Infinity;
  const tasks = events.filter((e) => e.pid === main.pid && e.tid === main.tid && (e.name === 'RunTask' || e.name === 'ThreadControllerImpl::RunTask') && e.ph === 'X' &&
    e.ts + e.dur >= start && e.ts <= end);
  const own = events.filter((e) => e.pid === main.pid && e.tid === main.tid && e.name === 'FunctionCall' && e.ph === 'X' &&
    ownScript(e.args?.data?.url ?? '') && e.ts + e.dur >= start && e.ts <= end)
    .sort((a, b) => (b.tdur ?? b.dur) - (a.tdur ?? a.dur));
  const top = own[0]?.args.data;
  return {
    longestMs: Math.max(0, ...tasks.map((e) => e.dur / 1000)),
    longestCpuMs: Math.max(0, ...tasks.map((e) => (e.tdur ?? e.dur) / 1000)),
    tasks: tasks.length,
    ownCpuMs: own.length ? (own[0].tdur ?? own[0].dur) / 1000 : 0,
    ownCall: top ? `${top.functionName || '(anonymous)'} ${top.url.split('/').pop()}:${top.lineNumber}` : '',
  };
}

// Default view at idle against full detail (?threshold=0) for one model.
export async function compareWithFullDetail(browser, url, src, { width = 800, height = 600, query = '', idleQuery = '' } = {}) {
  const open = async (q, trace = false) => {
    const page = await newPage(browser, { width, height });
    page.traced = trace ? await tracedTasks(browser, page, () => openIdle(page, url, src, q)) : null;
    if (!trace) await openIdle(page, url, src, q);
    return page;
  };
  const idlePage = await open([query, idleQuery].filter(Boolean).join('&'), true);
  const idle = { figures: await modelFigures(idlePage), pixels: await canvasPixels(idlePage), tasks: idlePage.traced };
  const background = await backgroundOf(idlePage);
  const fullPage = await open(`threshold=0${query ? `&${query}` : ''}`);
  const full = { figures: await modelFigures(fullPage), pixels: await canvasPixels(fullPage) };
  const difference = pixelDifference(idle.pixels, full.pixels, background);
  return { idle, full, difference, pages: [idlePage, fullPage] };
}

export { viewerOf };
