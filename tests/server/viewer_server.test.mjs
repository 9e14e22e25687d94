// The server as the viewer uses it: folders mounted under URL prefixes, and a mode that
// ignores Range as some static hosts do.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync, mkdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import http from 'node:http';
import { createStaticServer } from '../../server/static-server.mjs';

let dir, ranged, plain;
const logs = { ranged: [], plain: [] };
const bytes = Buffer.from(Array.from({ length: 300 }, (_, i) => (i * 13 + 1) & 0xff));

async function listen(server) {
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  return `http://127.0.0.1:${server.address().port}`;
}

function rawStatus(base, path) {
  const { port } = new URL(base);
  return new Promise((resolve, reject) => {
    http.get({ host: '127.0.0.1', port, path }, (res) => {
      res.resume();
      resolve(res.statusCode);
    }).on('error', reject);
  });
}

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'patchwave-mounts-'));
  for (const d of ['web', 'wasm/dist', 'models', 'models-deep']) mkdirSync(join(dir, d), { recursive: true });
  writeFileSync(join(dir, 'web/index.html'), 'page');
  writeFileSync(join(dir, 'web/app.js'), 'root app');
  writeFileSync(join(dir, 'wasm/dist/m.wasm'), Buffer.from([0, 97, 115, 109]));
  writeFileSync(join(dir, 'models/a.pwb'), bytes);
  writeFileSync(join(dir, 'models-deep/b.pwb'), 'deep');
  const mounts = [['/wasm/', join(dir, 'wasm')], ['/models/', join(dir, 'models')], ['/models/deep/', join(dir, 'models-deep')]];
  ranged = createStaticServer({ root: join(dir, 'web'), mounts, log: (l) => logs.ranged.push(l) });
  plain = createStaticServer({ root: join(dir, 'web'), mounts, ranges: false, log: (l) => logs.plain.push(l) });
  ranged.url = await listen(ranged);
  plain.url = await listen(plain);
});

after(() => {
  ranged.close();
  plain.close();
  rmSync(dir, { recursive: true, force: true });
});

test('mounts: each prefix serves its folder, the longest prefix wins, the root serves the rest', async () => {
  assert.equal(await (await fetch(`${ranged.url}/`)).text(), 'page');
  assert.equal(await (await fetch(`${ranged.url}/app.js`)).text(), 'root app');
  const wasm = await fetch(`${ranged.url}/wasm/dist/m.wasm`);
  assert.equal(wasm.headers.get('content-type'), 'application/wasm');
  assert.deepEqual([...new Uint8Array(await wasm.arrayBuffer())], [0, 97, 115, 109]);
  assert.equal(await (await fetch(`${ranged.url}/models/deep/b.pwb`)).text(), 'deep');
  assert.equal((await fetch(`${ranged.url}/models/b.pwb`)).status, 404);
  // Sent as written (fetch would normalise the dots): no way out of a mount.
  assert.equal(await rawStatus(ranged.url, '/wasm/%2e%2e/web/app.js'), 403);
  assert.equal(await rawStatus(ranged.url, '/wasm/../web/app.js'), 403);
});

test('mounts: ranges are served per mounted file and logged', async () => {
  const r = await fetch(`${ranged.url}/models/a.pwb`, { headers: { Range: 'bytes=10-19' } });
  assert.equal(r.status, 206);
  assert.equal(r.headers.get('content-range'), 'bytes 10-19/300');
  assert.deepEqual(Buffer.from(await r.arrayBuffer()), bytes.subarray(10, 20));
  assert.match(logs.ranged.at(-1), /GET \/models\/a\.pwb 206 10 10-19$/);
});

test('ranges: false answers a Range with the whole file (200), says so in the log and headers', async () => {
  const r = await fetch(`${plain.url}/models/a.pwb`, { headers: { Range: 'bytes=10-19' } });
  assert.equal(r.status, 200);
  assert.equal(r.headers.get('accept-ranges'), 'none');
  assert.equal(r.headers.get('content-range'), null);
  assert.deepEqual(Buffer.from(await r.arrayBuffer()), bytes);
  assert.match(logs.plain.at(-1), /GET \/models\/a\.pwb 200 300 ignored bytes=10-19$/);
  // Past the end is not 416 either: the host does not look at Range at all.
  assert.equal((await fetch(`${plain.url}/models/a.pwb`, { headers: { Range: 'bytes=900-' } })).status, 200);
});

test('delayMs holds each file response back', async () => {
  const slow = createStaticServer({ root: join(dir, 'web'), delayMs: 120, log: () => {} });
  const url = await listen(slow);
  try {
    const t = performance.now();
    assert.equal(await (await fetch(`${url}/app.js`)).text(), 'root app');
    assert.ok(performance.now() - t >= 110);
  } finally {
    slow.close();
  }
});

test('delayMs as a function of the path delays only what it names', async () => {
  const slow = createStaticServer({ root: join(dir, 'web'), delayMs: (p) => (p.endsWith('.js') ? 150 : 0), log: () => {} });
  const url = await listen(slow);
  try {
    let t = performance.now();
    await (await fetch(`${url}/index.html`)).text();
    assert.ok(performance.now() - t < 140);
    t = performance.now();
    await (await fetch(`${url}/app.js`)).text();
    assert.ok(performance.now() - t >= 140);
  } finally {
    slow.close();
  }
});
