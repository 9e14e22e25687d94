// Measures what the viewer shows of each model at the page's default view, once idle,
// against full detail (?threshold=0): bytes at idle of the total, the share of the
// model's pixels that differ by more than 24/255, bytes and triangles at first render,
// the viewer's longest handler and the page's longest task. Prints one line a model.
//   node web/docs/measure.mjs [--size 800x600] [--models DIR] [--query Q] [NAME ...]
// Q: more of the page's query for both renders (e.g. up=z), or for the idle one
// only with --idle-query (e.g. threshold=2, to try a pixel threshold).
// NAME: sample (server/make-sample.sh) or a mesh of ../shared/data (encoded with the
// encoder's defaults into DIR, default build/models, and kept there). Default: sample,
// horse, venus, bunny. Needs the native tool, the wasm module and Debian's chromium.
import { parseArgs } from 'node:util';
import { cpus, loadavg } from 'node:os';
import { join } from 'node:path';
import { repo, startServer, launchBrowser, sampleBundle } from '../../tests/e2e/support.mjs';
import { compareWithFullDetail, sharedBundle, haveSharedData } from '../../tests/e2e/views.mjs';

const { values, positionals } = parseArgs({
  allowPositionals: true,
  options: {
    size: { type: 'string', default: '800x600' }, models: { type: 'string', default: join(repo, 'build/models') },
    query: { type: 'string', default: '' }, 'idle-query': { type: 'string', default: '' },
  },
});
const [width, height] = values.size.split('x').map(Number);
const names = positionals.length ? positionals : ['sample', ...(haveSharedData ? ['horse', 'venus', 'bunny'] : [])];
const files = names.map((n) => (n === 'sample' ? sampleBundle(values.models) : sharedBundle(n, values.models)));
const { server, url } = await startServer({ models: values.models });
const browser = await launchBrowser();
const kb = (b) => (b / 1024).toFixed(1);
const handlers = (h) => Object.entries(h).map(([k, v]) => `${k} ${v.toFixed(1)}`).join(', ');
try {
  console.log(`load average ${loadavg().map((x) => x.toFixed(1)).join(' ')} on ${cpus().length} cores`);
  console.log(`${width}x${height}, page defaults vs ?threshold=0; pixels differing by more than 24/255 of the model's`);
  for (const [k, name] of names.entries()) {
    const src = `models/${files[k].split('/').pop()}`;
    const { idle, full, difference, pages } = await compareWithFullDetail(browser, url, src, { width, height, query: values.query, idleQuery: values['idle-query'] });
    const f = idle.figures;
    console.log(`${name.padEnd(10)} idle ${f.bytes} of ${f.fileSize} B (${((100 * f.bytes) / f.fileSize).toFixed(1)} %), ` +
      `${(100 * difference.share).toFixed(2)} % of ${difference.model} pixels differ; first render after ${f.firstRenderBytes} B ` +
      `(${kb(f.firstRenderBytes)} KiB), ${f.firstFaces} triangles; ${f.faces} at idle, ${full.figures.faces} at full detail; ` +
      `longest handler ${f.longestHandlerMs.toFixed(1)} ms (${handlers(f.handlers)}); longest task while streaming ` +
      `${idle.tasks.longestMs.toFixed(1)} ms, ${idle.tasks.longestCpuMs.toFixed(1)} ms of CPU (of ${idle.tasks.tasks} tasks); ` +
      `longest own callback ${idle.tasks.ownCpuMs.toFixed(1)} ms of CPU (${idle.tasks.ownCall})`);
    for (const p of pages) await p.close();
  }
} finally {
  await browser.close();
  server.close();
}
