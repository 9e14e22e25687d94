// StreamAssembler: puts the bytes of a bundle, from whatever requests and in whatever
// order they arrive, into what the decoder takes. Before the chunk table is known it
// keeps every piece. Then it gives the base chunk whole, once, and each stream's bytes
// in order from where that stream stands (a stream's pieces before the base is out
// wait for it: the decoder needs the base first). Offsets and lengths are the module's
// (the index's chunk table); nothing here reads the format. No three.js: Node tests it.
export class StreamAssembler {
  constructor() {
    this.pending = [];     // [offset, bytes] of the file, kept until the chunk table is known
    this.base = null;      // {offset, length} of the base chunk
    this.basePieces = [];  // the base chunk's bytes so far, in order
    this.baseHave = 0;
    this.baseDone = false;
    this.streams = [];     // {stream, offset, length} by stream number
    this.received = [];    // bytes of each stream given out (or waiting for the base)
    this.failed = [];      // streams given up: their bytes are no longer taken
    this.held = [];        // {stream, bytes, end} taken before the base was out
  }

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

  // The chunk table: the base's range, and each stream's ({stream, offset, length}).
  // Returns what was kept meanwhile, for take() in the order it came.
  setTable(base, streams) {
    this.base = { offset: base.offset, length: base.length };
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
  // feeds: [{stream, bytes, end (the stream's last byte is in)}]}, in the order to give them.
  take(offset, bytes) {
    if (!this.known) {
      this.pending.push([offset, bytes.slice()]);
      return { base: null, feeds: [] };
    }
    const base = this.takeBase(offset, bytes);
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
      return { base, feeds: [] };
    }
    const out = this.held.concat(feeds);
    this.held = [];
    return { base, feeds: out };
  }

  // The next bytes of the base chunk, if these hold them; the chunk once it is whole.
  takeBase(offset, bytes) {
    if (this.baseDone) return null;
    const { offset: at, length } = this.base;
    const from = at + this.baseHave;
    if (offset > from || offset + bytes.length <= from) return null;
    const piece = bytes.slice(from - offset, Math.min(bytes.length, at + length - offset));
    this.basePieces.push(piece);
    this.baseHave += piece.length;
    if (this.baseHave < length) return null;
    this.baseDone = true;
    const whole = new Uint8Array(length);
    let k = 0;
    for (const p of this.basePieces) {
      whole.set(p, k);
      k += p.length;
    }
    this.basePieces = [];
    return whole;
  }

  // Stream `stream` is given up: its bytes are not taken any more (nor those held).
  fail(stream) {
    this.failed[stream] = true;
    this.held = this.held.filter((f) => f.stream !== stream);
  }
}
