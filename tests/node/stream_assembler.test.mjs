// The viewer's stream assembler (web/stream-assembler.js): bytes from any requests become
// the base chunk, whole and first, then each stream's bytes in order; nothing is given twice.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { StreamAssembler } from '../../web/stream-assembler.js';
import { random } from './support.mjs';

// A made-up layout (the module gives the real one): header and index, base, three streams.
const base = { offset: 300, length: 500 };
const streams = [
  { stream: 0, offset: 800, length: 1000 },
  { stream: 1, offset: 1800, length: 0 },
  { stream: 2, offset: 1800, length: 700 },
];
const rng = random(21);
const file = Uint8Array.from({ length: 2500 }, () => Math.floor(rng() * 256));

// Everything `take` gives for `pieces` ([offset, length] of the file, in that order).
function assemble(assembler, pieces) {
  const out = { bases: [], feeds: [] };
  for (const [offset, length] of pieces) {
    const { base: b, feeds } = assembler.take(offset, file.subarray(offset, offset + length));
    if (b) out.bases.push({ b, before: out.feeds.length });
    out.feeds.push(...feeds);
  }
  return out;
}

// The bytes given for stream s, joined, and whether its end was marked.
function joined(feeds, s) {
  const mine = feeds.filter((f) => f.stream === s);
  const bytes = new Uint8Array(mine.reduce((n, f) => n + f.bytes.length, 0));
  let k = 0;
  for (const f of mine) { bytes.set(f.bytes, k); k += f.bytes.length; }
  return { bytes, ends: mine.filter((f) => f.end).length, lastIsEnd: mine.at(-1)?.end ?? false };
}

test('before the chunk table: pieces are kept, and the bytes from the start counted', () => {
  const a = new StreamAssembler();
  assert.equal(a.known, false);
  a.take(100, file.subarray(100, 200));
  assert.equal(a.contiguous(), 0);
  a.take(0, file.subarray(0, 64));
  assert.equal(a.contiguous(), 64);
  a.take(64, file.subarray(64, 150));
  assert.equal(a.contiguous(), 200);
  assert.deepEqual(a.bytesFrom(10, 190), file.subarray(10, 190));
  const kept = a.setTable(base, streams);
  assert.equal(kept.length, 3);
  assert.equal(a.known, true);
});

test('pieces of any size, in file order: the base whole and first, then each stream in order', () => {
  for (let trial = 0; trial < 20; trial++) {
    const a = new StreamAssembler();
    a.setTable(base, streams);
    const pieces = [];
    for (let at = base.offset; at < file.length;) {
      const n = 1 + Math.floor(rng() * 400);
      pieces.push([at, Math.min(n, file.length - at)]);
      at += n;
    }
    const { bases, feeds } = assemble(a, pieces);
    assert.equal(bases.length, 1);
    assert.deepEqual(bases[0].b, file.subarray(base.offset, base.offset + base.length));
    assert.equal(bases[0].before, 0, 'no stream bytes before the base');
    for (const s of streams) {
      const { bytes, ends, lastIsEnd } = joined(feeds, s.stream);
      assert.deepEqual(bytes, file.subarray(s.offset, s.offset + s.length), `stream ${s.stream}`);
      assert.equal(ends, s.length ? 1 : 0);
      assert.equal(lastIsEnd, s.length > 0);
      assert.equal(a.received[s.stream], s.length);
    }
  }
});

test('stream bytes before the base wait for it; repeated and skipped-ahead bytes are not taken', () => {
  const a = new StreamAssembler();
  a.setTable(base, streams);
  // The first stream's start, then the base in two requests, then the stream again.
  const { bases, feeds } = assemble(a, [[800, 200], [300, 250], [550, 250], [800, 300], [1500, 100], [1100, 700]]);
  assert.equal(bases.length, 1);
  assert.equal(bases[0].before, 0);
  assert.deepEqual(joined(feeds, 0).bytes, file.subarray(800, 1800));
  assert.equal(a.received[2], 0);
});

test('a stream given up takes no more bytes', () => {
  const a = new StreamAssembler();
  a.setTable(base, streams);
  assemble(a, [[300, 500], [800, 100]]);
  a.fail(0);
  const { feeds } = assemble(a, [[900, 900], [1800, 700]]);
  assert.deepEqual(feeds.map((f) => f.stream), [2]);
  assert.equal(a.received[0], 100);
  assert.equal(a.failed[0], true);
});

test('the exact tail is given whole, once, from pieces of any request', () => {
  const exact = { offset: 2500 - 300, length: 300 };
  const short = streams.map((st) => (st.stream === 2 ? { ...st, length: 400 } : st));  // the tail follows it
  for (let trial = 0; trial < 10; trial++) {
    const a = new StreamAssembler();
    a.setTable(base, short, exact);
    const tails = [];
    for (let at = base.offset; at < file.length;) {
      const n = 1 + Math.floor(rng() * 120);
      const { exact: whole } = a.take(at, file.subarray(at, Math.min(file.length, at + n)));
      if (whole) tails.push({ whole, at });
      at += n;
    }
    assert.equal(tails.length, 1);
    assert.deepEqual(tails[0].whole, file.subarray(exact.offset, exact.offset + exact.length));
    assert.equal(a.exactHave, exact.length);
    // Its bytes again are not taken again, nor given to any stream.
    const again = a.take(exact.offset, file.subarray(exact.offset));
    assert.equal(again.exact, null);
    assert.deepEqual(again.feeds, []);
  }
  // Without a tail there is nothing to give.
  const plain = new StreamAssembler();
  plain.setTable(base, streams);
  assert.equal(plain.take(0, file).exact, null);
  assert.equal(plain.exactHave, 0);
});
