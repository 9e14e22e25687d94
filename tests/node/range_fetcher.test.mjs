// The viewer's range fetcher (web/range-fetcher.js) against a fetch() that serves a file
// the way hosts do: 206 with Content-Range, or 200 with everything when it ignores Range,
// bodies that break off, requests that fail and then work.
import { test, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { RangeFetcher } from '../../web/range-fetcher.js';
import { random } from './support.mjs';

const file = (() => {
  const rng = random(9);
  return Uint8Array.from({ length: 5000 }, () => Math.floor(rng() * 256));
})();
const realFetch = globalThis.fetch;
afterEach(() => { globalThis.fetch = realFetch; });

// A host for `file`: options ranges (false: 200 and the whole file), failures (that many
// requests fail before any byte), cutAfter (the first body breaks off after so many bytes),
// pieceBytes (bodies come in pieces of that size).
function host({ ranges = true, failures = 0, cutAfter = Infinity, pieceBytes = 700 } = {}) {
  const seen = [];
  globalThis.fetch = async (url, { headers, signal }) => {
    const [, a, b] = /bytes=(\d+)-(\d+)/.exec(headers.Range);
    seen.push(headers.Range);
    if (signal.aborted) throw signal.reason;
    if (failures-- > 0) throw new TypeError('network down');
    const [start, end] = ranges ? [Number(a), Math.min(file.length, Number(b) + 1)] : [0, file.length];
    const body = file.slice(start, end);
    const cut = cutAfter;
    cutAfter = Infinity;
    const limit = Math.min(body.length, cut);
    let at = 0;
    const stream = new ReadableStream({
      pull(c) {
        if (at < limit) {
          c.enqueue(body.slice(at, Math.min(at + pieceBytes, limit)));
          at += pieceBytes;
        } else if (limit < body.length) c.error(new TypeError('connection reset'));
        else c.close();
      },
    });
    return new Response(stream, ranges
      ? { status: 206, headers: { 'Content-Range': `bytes ${start}-${end - 1}/${file.length}` } }
      : { status: 200 });
  };
  return seen;
}

// A fetcher whose delivered bytes land in `got` (a copy of the file as far as it came).
function fetcher(settings = {}) {
  const got = new Uint8Array(file.length);
  const pieces = [];
  const retries = [];
  const stats = { requests: 0, inFlight: 0, bytesLoaded: 0, rangeMode: 'unknown', started: 0 };
  const f = new RangeFetcher('http://host/model.pwb', { retries: 3, retryDelayMs: 1, ...settings }, {
    stats,
    onBytes: (offset, bytes) => { got.set(bytes, offset); pieces.push([offset, bytes.length]); },
    onRetry: (error, key, attempt) => retries.push([key, attempt, error.message]),
  });
  return { f, got, pieces, retries, stats };
}

test('ranges: each response is read in pieces, at its offsets; the log and the counters follow', async () => {
  host();
  const { f, got, pieces, stats } = fetcher();
  await f.fetch(1000, 3000, { key: 'p0' });
  assert.deepEqual(got.subarray(1000, 3000), file.subarray(1000, 3000));
  assert.ok(pieces.length > 1, 'read progressively');
  assert.deepEqual(f.log.map(({ start, end, stream, status }) => [start, end, stream, status]), [[1000, 3000, 'p0', 206]]);
  assert.deepEqual([stats.requests, stats.inFlight, stats.bytesLoaded, stats.rangeMode], [1, 0, 2000, 'ranges']);
  assert.equal(f.busy('p0'), false);
});

test('a host that ignores Range: the first 200 is read whole from offset 0, the others are cancelled', async () => {
  host({ ranges: false });
  const { f, got, stats } = fetcher();
  const first = f.fetch(0, 100);
  const other = f.fetch(3000, 4000, { key: 's1' });
  await first;
  await other;  // answered with the whole file too: dropped, not read
  assert.equal(f.wholeFile, true);
  assert.match(stats.rangeMode, /whole file/);
  assert.deepEqual(got, file);
  assert.equal(stats.bytesLoaded, file.length);
});

test('a failed request is made again after a back-off, from where its bytes stopped', async () => {
  const seen = host({ failures: 2 });
  const { f, got, retries } = fetcher();
  await f.fetch(0, 2000, { key: 'p1', retry: true });
  assert.deepEqual(retries.map(([key, attempt]) => [key, attempt]), [['p1', 1], ['p1', 2]]);
  assert.deepEqual(got.subarray(0, 2000), file.subarray(0, 2000));
  assert.deepEqual(seen, ['bytes=0-1999', 'bytes=0-1999', 'bytes=0-1999']);
  // A body that breaks off: the next request asks for the rest only.
  const cut = host({ cutAfter: 900 });
  const again = fetcher();
  await again.f.fetch(1000, 3000, { key: 'p2', retry: true });
  assert.deepEqual(cut, ['bytes=1000-2999', 'bytes=1900-2999']);
  assert.deepEqual(again.got.subarray(1000, 3000), file.subarray(1000, 3000));
  assert.equal(again.stats.bytesLoaded, 2000, 'no byte twice');
});

test('retries are spent, then the error stands; requests without retry fail at once', async () => {
  host({ failures: 10 });
  const { f, retries } = fetcher({ retries: 2 });
  await assert.rejects(f.fetch(0, 100, { key: 'p0', retry: true }), /network down/);
  assert.equal(retries.length, 2);
  host({ failures: 1 });
  const once = fetcher();
  await assert.rejects(once.f.fetch(0, 100), /network down/);
  assert.equal(once.retries.length, 0);
});

test('HTTP errors and a wrong Content-Range are errors; a cancelled request rejects as aborted', async () => {
  globalThis.fetch = async () => new Response('gone', { status: 404, statusText: 'Not Found' });
  await assert.rejects(fetcher().f.fetch(0, 10), /HTTP 404 Not Found for bytes 0-9/);
  globalThis.fetch = async () => new Response('x', { status: 206, headers: { 'Content-Range': 'bytes 5-5/10' } });
  await assert.rejects(fetcher().f.fetch(0, 10), /bad Content-Range/);
  host({ failures: 1 });
  const { f, stats } = fetcher({ retryDelayMs: 10_000 });
  const pending = f.fetch(0, 100, { key: 'p3', retry: true });
  await new Promise((resolve) => setTimeout(resolve, 20));
  assert.equal(f.busy('p3'), true, 'busy while it waits to try again');
  f.abort('p3');
  await assert.rejects(pending, { name: 'AbortError' });
  assert.equal(stats.aborted, 1);
  assert.equal(f.busy('p3'), false);
});
