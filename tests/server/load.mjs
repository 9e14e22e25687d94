// Bounded load on the development server, over loopback only: `clients` concurrent
// keep-alive clients fetch random byte ranges of one file for `seconds`, and every body
// is checked against the file. Prints requests/s, latency percentiles, errors, wrong
// bodies and the server's memory.
//   node tests/server/load.mjs [--seconds 20] [--clients 64] [--size 4194304]
import http from 'node:http';
import { mkdtempSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { randomBytes } from 'node:crypto';
import { parseArgs } from 'node:util';
import { pathToFileURL } from 'node:url';
import { createStaticServer } from '../../server/static-server.mjs';

export async function runLoad({ seconds = 3, clients = 32, size = 1 << 20, seed = 1 } = {}) {
  const dir = mkdtempSync(join(tmpdir(), 'patchwave-load-'));
  const content = randomBytes(size);
  writeFileSync(join(dir, 'model.pwb'), content);
  const server = createStaticServer({ root: dir, log: () => {} });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  const { port } = server.address();
  const agent = new http.Agent({ keepAlive: true, maxSockets: clients });
  let state = seed >>> 0;
  const random = () => ((state = (state * 1664525 + 1013904223) >>> 0) / 2 ** 32);
  const latencies = [];
  let errors = 0, wrong = 0, bytes = 0;
  const rssBefore = process.memoryUsage().rss;
  const deadline = Date.now() + seconds * 1000;

  const one = () => new Promise((resolve) => {
    const start = Math.floor(random() * size);
    const length = 1 + Math.floor(random() * Math.min(65536, size - start));
    const t0 = process.hrtime.bigint();
    const req = http.get({ host: '127.0.0.1', port, path: '/model.pwb', agent,
      headers: { Range: `bytes=${start}-${start + length - 1}` } }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => {
        latencies.push(Number(process.hrtime.bigint() - t0) / 1e6);
        const body = Buffer.concat(chunks);
        bytes += body.length;
        if (res.statusCode !== 206 || !body.equals(content.subarray(start, start + length))) wrong++;
        resolve();
      });
      res.on('error', () => { errors++; resolve(); });
    });
    req.on('error', () => { errors++; resolve(); });
  });
  const worker = async () => { while (Date.now() < deadline) await one(); };
  const t0 = Date.now();
  await Promise.all(Array.from({ length: clients }, worker));
  const elapsed = (Date.now() - t0) / 1000;
  const rssAfter = process.memoryUsage().rss;
  agent.destroy();
  await new Promise((resolve) => server.close(resolve));
  rmSync(dir, { recursive: true, force: true });
  latencies.sort((a, b) => a - b);
  const pct = (p) => latencies[Math.min(latencies.length - 1, Math.floor(p * latencies.length))] ?? 0;
  return {
    seconds: elapsed, clients, requests: latencies.length, errors, wrong,
    requestsPerSecond: latencies.length / elapsed, megabytesPerSecond: bytes / elapsed / 1e6,
    p50: pct(0.5), p95: pct(0.95), p99: pct(0.99), max: latencies.at(-1) ?? 0,
    rssBeforeMB: rssBefore / 1e6, rssAfterMB: rssAfter / 1e6,
  };
}

export function formatLoad(r) {
  return `${r.requests} range requests by ${r.clients} clients in ${r.seconds.toFixed(1)} s: ` +
    `${r.requestsPerSecond.toFixed(0)} req/s, ${r.megabytesPerSecond.toFixed(1)} MB/s; ` +
    `latency p50 ${r.p50.toFixed(2)} ms, p95 ${r.p95.toFixed(2)} ms, p99 ${r.p99.toFixed(2)} ms, ` +
    `max ${r.max.toFixed(2)} ms; errors ${r.errors}, wrong bodies ${r.wrong}; ` +
    `process RSS ${r.rssBeforeMB.toFixed(0)} -> ${r.rssAfterMB.toFixed(0)} MB (server and clients share it)`;
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  const { values } = parseArgs({ options: {
    seconds: { type: 'string', default: '20' }, clients: { type: 'string', default: '64' },
    size: { type: 'string', default: String(4 << 20) } } });
  console.log('reproduce: node tests/server/load.mjs --seconds 20 --clients 64');
  console.log(formatLoad(await runLoad({ seconds: Number(values.seconds), clients: Number(values.clients),
    size: Number(values.size) })));
}
