// The development server as a viewer and an attacker meet it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import { mkdtempSync, writeFileSync, mkdirSync, symlinkSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import net from 'node:net';
import { createStaticServer, parseRange } from '../../server/static-server.mjs';

let dir, server, port;
const log = [];
const bytes = Buffer.from(Array.from({ length: 1000 }, (_, i) => (i * 7 + 3) & 0xff));

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'patchwave-serve-'));
  const root = join(dir, 'root');
  mkdirSync(join(root, 'sub'), { recursive: true });
  writeFileSync(join(root, 'model.pwb'), bytes);
  writeFileSync(join(root, 'patchwave.wasm'), Buffer.from([0, 97, 115, 109]));
  writeFileSync(join(root, 'index.html'), '<!doctype html>home');
  writeFileSync(join(root, 'sub', 'index.html'), 'sub');
  writeFileSync(join(dir, 'secret.txt'), 'outside the root');
  symlinkSync(join(dir, 'secret.txt'), join(root, 'link-out.txt'));
  symlinkSync(join(root, 'model.pwb'), join(root, 'link-in.pwb'));
  server = createStaticServer({ root, log: (line) => log.push(line), headersTimeoutMs: 500, requestTimeoutMs: 1000 });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  port = server.address().port;
});

after(() => {
  server.close();
  rmSync(dir, { recursive: true, force: true });
});

// A request with the path sent exactly as written (fetch would normalise "..").
function raw(path, headers = {}, method = 'GET') {
  return new Promise((resolve, reject) => {
    const req = http.request({ host: '127.0.0.1', port, path, method, headers }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks) }));
    });
    req.on('error', reject);
    req.end();
  });
}

test('whole file, HEAD, MIME types, CORS', async () => {
  const r = await raw('/model.pwb');
  assert.equal(r.status, 200);
  assert.deepEqual(r.body, bytes);
  assert.equal(r.headers['accept-ranges'], 'bytes');
  assert.equal(r.headers['content-length'], '1000');
  assert.equal(r.headers['access-control-allow-origin'], '*');
  assert.match(r.headers['access-control-expose-headers'], /Content-Range/);
  assert.equal((await raw('/patchwave.wasm')).headers['content-type'], 'application/wasm');
  const head = await raw('/model.pwb', {}, 'HEAD');
  assert.equal(head.status, 200);
  assert.equal(head.headers['content-length'], '1000');
  assert.equal(head.body.length, 0);
  assert.equal((await raw('/')).body.toString(), '<!doctype html>home');
  assert.equal((await raw('/sub/')).body.toString(), 'sub');
  const pre = await raw('/model.pwb', { Origin: 'http://example.test', 'Access-Control-Request-Headers': 'range' }, 'OPTIONS');
  assert.equal(pre.status, 204);
  assert.match(pre.headers['access-control-allow-headers'], /Range/);
  assert.equal((await raw('/model.pwb', {}, 'POST')).status, 405);
});

test('single ranges: closed, open-ended, suffix; 416 past the end', async () => {
  let r = await raw('/model.pwb', { Range: 'bytes=10-19' });
  assert.equal(r.status, 206);
  assert.equal(r.headers['content-range'], 'bytes 10-19/1000');
  assert.deepEqual(r.body, bytes.subarray(10, 20));
  r = await raw('/model.pwb', { Range: 'bytes=990-' });
  assert.equal(r.status, 206);
  assert.deepEqual(r.body, bytes.subarray(990));
  r = await raw('/model.pwb', { Range: 'bytes=-5' });
  assert.equal(r.status, 206);
  assert.equal(r.headers['content-range'], 'bytes 995-999/1000');
  assert.deepEqual(r.body, bytes.subarray(995));
  r = await raw('/model.pwb', { Range: 'bytes=500-5000' });  // clipped to the end
  assert.equal(r.status, 206);
  assert.equal(r.body.length, 500);
  r = await raw('/model.pwb', { Range: 'bytes=1000-' });
  assert.equal(r.status, 416);
  assert.equal(r.headers['content-range'], 'bytes */1000');
  const fromPage = await fetch(`http://127.0.0.1:${port}/model.pwb`, { headers: { Range: 'bytes=0-4' } });
  assert.equal(fromPage.status, 206);
  assert.equal((await fromPage.arrayBuffer()).byteLength, 5);
  assert.ok(log.some((line) => / 206 10 10-19$/.test(line)), 'the access log names the range served');
});

test('malformed, multiple and overflowing ranges', async () => {
  for (const range of ['bytes=0-1,5-6', 'garbage', 'bytes=', 'bytes=5-2', 'items=0-3', 'bytes=--3']) {
    const r = await raw('/model.pwb', { Range: range });
    assert.equal(r.status, 200, range);
    assert.equal(r.body.length, 1000, range);
  }
  assert.equal((await raw('/model.pwb', { Range: 'bytes=99999999999999999999-' })).status, 416);
  assert.equal((await raw('/model.pwb', { Range: 'bytes=-0' })).status, 416);
  assert.deepEqual(parseRange('bytes=-99999999999999999999', 10), { start: 0, end: 9 });
  assert.equal(parseRange(undefined, 10), null);
});

test('ETag, If-None-Match and If-Range', async () => {
  const first = await raw('/model.pwb');
  const etag = first.headers.etag;
  assert.match(etag, /^"[0-9a-f]+-[0-9a-f]+"$/);
  assert.equal((await raw('/model.pwb', { 'If-None-Match': etag })).status, 304);
  const fresh = await raw('/model.pwb', { Range: 'bytes=0-9', 'If-Range': etag });
  assert.equal(fresh.status, 206);
  const stale = await raw('/model.pwb', { Range: 'bytes=0-9', 'If-Range': '"0-0"' });
  assert.equal(stale.status, 200);
  assert.equal(stale.body.length, 1000);
  const byDate = await raw('/model.pwb', { Range: 'bytes=0-9', 'If-Range': first.headers['last-modified'] });
  assert.equal(byDate.status, 206);
});

test('no path leaves the root', async () => {
  for (const path of ['/../secret.txt', '/sub/../../secret.txt', '/%2e%2e/secret.txt', '/%2E%2E%2fsecret.txt',
    '/sub/%2e%2e/%2e%2e/secret.txt', '/..%5csecret.txt', '/%252e%252e/secret.txt', '/link-out.txt',
    '/model.pwb%00.txt', '/%zz']) {
    const r = await raw(path);
    assert.ok([400, 403, 404].includes(r.status), `${path}: ${r.status}`);
    assert.ok(!r.body.toString().includes('outside the root'), path);
  }
  const inside = await raw('/link-in.pwb');  // a symlink that stays inside is fine
  assert.equal(inside.status, 200);
  assert.equal((await raw('/missing.pwb')).status, 404);
});

test('huge headers are refused and silent clients are cut off', async () => {
  const big = await raw('/model.pwb', { 'X-Filler': 'a'.repeat(64 * 1024) }).catch((e) => ({ status: e.code }));
  assert.ok(big.status === 431 || big.status === 'ECONNRESET', `got ${big.status}`);
  // A client that opens a connection and sends half a request line.
  const closed = await new Promise((resolve) => {
    const socket = net.connect(port, '127.0.0.1', () => socket.write('GET /model.pwb HTTP/1.1\r\nHost: x\r\n'));
    const t0 = Date.now();
    socket.on('data', () => {});
    socket.on('close', () => resolve(Date.now() - t0));
    setTimeout(() => { socket.destroy(); resolve(Infinity); }, 5000);
  });
  assert.ok(closed < 4000, `the server kept a silent client for ${closed} ms`);
});
