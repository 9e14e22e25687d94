// StreamAssembler: puts the bytes of a bundle, from whatever requests and in whatever
// order they arrive, into what the decoder takes. Before the chunk table is known it
// keeps every piece. Then it gives the base chunk whole, once, and each stream's bytes
// in order from where that stream stands (a stream's pieces before the base is out
// wait for it: the decoder needs the base first), and the exact tail whole, once.
// Offsets and lengths are the module's (the index's chunk table); nothing here reads
// the format. No three.js: Node tests it.
export class StreamAssembler {
  constructor() {
    this.pending = [];     // [offset, bytes] of the file, kept until the chunk table is known
    this.base = null;      // the base chunk {offset, length, pieces (its bytes so far), have, done}
    this.streams = [];     // {stream, offset, length} by stream number
    this.received = [];    // bytes of each stream given out (or waiting for the base)
    this.failed = [];      // streams given up: their bytes are no longer taken
    this.held = [];        // {stream, bytes, end} taken before the base was out
    this.exact = null;     // the exact tail's chunk, as the base's, if there is one
  }

  get baseHave() { return this.base?.have ?? 0; }
  get baseDone() { return this.base?.done ?? false; }
  // Bytes of the exact tail received (0 without one).
  get exactHave() { return this.exact?.have ?? 0; }

  get known() { return this.base !== null; }

  // Bytes known from the start of the file, among those kept.
  contiguous() {
    let have = 0;
    for (const [o, b] of [...this.pending].sort((x, y) => x[0] - y[0])) if (o <= have) have = Math.max(have, o + b.length);
    return have;
  }

  // Bytes [start, end) of the file from those kept (zeros where none came).
  bytesFrom(start, end) {
    const out = new Uint8Array(end - start);
    for (const [o, b] of this.pending) {
      const from = Math.max(start, o), to = Math.min(end, o + b.length);
      if (to > from) out.set(b.subarray(from - o, to - o), from - start);
    }
    return out;
  }

  // The chunk table: the base's range, each stream's ({stream, offset, length}) and the
  // exact tail's ({offset, length}, or null). Returns what was kept meanwhile, for take()
  // in the order it came.
  setTable(base, streams, exact = null) {
    this.base = wholeChunk(base);
    this.exact = exact ? wholeChunk(exact) : null;
    this.streams = [];
    for (const s of streams) this.streams[s.stream] = { stream: s.stream, offset: s.offset, length: s.length };
    this.received = this.streams.map(() => 0);
    this.failed = this.streams.map(() => false);
    const kept = this.pending;
    this.pending = [];
    return kept;
  }

  // Bytes [offset, offset + bytes.length) of the file. Before the chunk table: kept.
  // After: {base (the whole base chunk, the first time it is complete, else null),
  // feeds: [{stream, bytes, end (the stream's last byte is in)}], in the order to give
  // them, exact (the whole exact tail, the first time it is complete, else null)}.
  take(offset, bytes) {
    if (!this.known) {
      this.pending.push([offset, bytes.slice()]);
      return { base: null, feeds: [], exact: null };
    }
    const exact = this.exact ? takeWhole(this.exact, offset, bytes) : null;
    const base = takeWhole(this.base, offset, bytes);
    const feeds = [];
    const end = offset + bytes.length;
    for (const s of this.streams) {
      if (!s) continue;
      const from = s.offset + this.received[s.stream];
      if (this.failed[s.stream] || this.received[s.stream] >= s.length || offset > from || end <= from) continue;
      const piece = bytes.slice(from - offset, Math.min(bytes.length, s.offset + s.length - offset));
      this.received[s.stream] += piece.length;
      feeds.push({ stream: s.stream, bytes: piece, end: this.received[s.stream] === s.length });
    }
    if (!this.baseDone) {
      this.held.push(...feeds);
      return { base, feeds: [], exact };
    }
    const out = this.held.concat(feeds);
    this.held = [];
    return { base, feeds: out, exact };
  }

  // Stream `stream` is given up: its bytes are not taken any more (nor those held).
  fail(stream) {
    this.failed[stream] = true;
    this.held = this.held.filter((f) => f.stream !== stream);
  }
}

// A chunk the decoder takes whole (the base, the exact tail): its range, its bytes so far.
function wholeChunk({ offset, length }) {
  return { offset, length, pieces: [], have: 0, done: false };
}

// The next bytes of a whole-taken chunk, if [offset, offset + bytes.length) holds them;
// its bytes in one array once it is complete, the first time.
function takeWhole(chunk, offset, bytes) {
  if (chunk.done) return null;
  const from = chunk.offset + chunk.have;
  if (offset > from || offset + bytes.length <= from) return null;
  const piece = bytes.slice(from - offset, Math.min(bytes.length, chunk.offset + chunk.length - offset));
  chunk.pieces.push(piece);
  chunk.have += piece.length;
  if (chunk.have < chunk.length) return null;
  chunk.done = true;
  const whole = new Uint8Array(chunk.length);
  let k = 0;
  for (const p of chunk.pieces) {
    whole.set(p, k);
    k += p.length;
  }
  chunk.pieces = [];
  return whole;
}
