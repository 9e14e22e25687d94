// RangeFetcher: HTTP range requests on one URL, for one model. Each response body is read
// progressively and handed on as it arrives (onBytes(offset, bytes), offsets in the
// file); a request can be cancelled by its key (AbortController); a failed request may
// be made again, with back-off, from where its bytes stopped. A server that ignores
// Range answers with the whole file (200): the fetcher then reads that one response,
// cancels the others and requests nothing more (`wholeFile`).
// No three.js and no bundle format here: it moves bytes.

// A promise that settles after `ms`, or rejects with the signal's reason when it aborts.
function pause(ms, signal) {
  return new Promise((resolve, reject) => {
    if (signal.aborted) return reject(signal.reason);
    const timer = setTimeout(resolve, ms);
    signal.addEventListener('abort', () => {
      clearTimeout(timer);
      reject(signal.reason);
    }, { once: true });
  });
}

export class RangeFetcher {
  // settings: {retries, retryDelayMs}; stats: the model's counters (requests, inFlight,
  // bytesLoaded, aborted, rangeMode, started), counted into here; onBytes(offset, bytes)
  // gets every piece; onRetry(error, key, attempt) hears of each request made again.
  constructor(url, { retries, retryDelayMs }, { stats, onBytes, onRetry }) {
    this.url = url;
    this.retries = retries;
    this.retryDelayMs = retryDelayMs;
    this.stats = stats;
    this.onBytes = onBytes;
    this.onRetry = onRetry;
    this.inflight = new Map();  // key -> {controller, start, end} of a request still open
    this.log = [];              // per response: {start, end, stream (its key), status, ms}
    this.wholeFile = false;     // the server ignores Range: one response brings everything
  }

  busy(key) { return this.inflight.has(key); }

  // GET [start, end) (end exclusive). Resolves once the body is read; rejects with an
  // AbortError when cancelled, or with the error once `retry` attempts are spent. A
  // request with a key can be cancelled by it.
  async fetch(start, end, { key = null, retry = false } = {}) {
    const record = { controller: new AbortController(), start, end };
    if (key !== null) this.inflight.set(key, record);
    try {
      for (let attempt = 1; ; attempt++) {
        try {
          return await this.get(record, key);
        } catch (error) {
          if (error.name === 'AbortError' || !retry || attempt > this.retries || this.wholeFile) throw error;
          this.onRetry(error, key, attempt);
          await pause(this.retryDelayMs * 2 ** attempt, record.controller.signal);
        }
      }
    } finally {
      if (key !== null && this.inflight.get(key) === record) this.inflight.delete(key);
    }
  }

  // Cancels the request of `key`: what it delivered stays delivered. `counted`: the
  // model's stats count it (a request the view no longer wants).
  abort(key, counted = true) {
    const r = this.inflight.get(key);
    if (!r) return;
    r.controller.abort();
    this.inflight.delete(key);
    if (counted) this.stats.aborted = (this.stats.aborted ?? 0) + 1;
  }

  close() {
    for (const r of this.inflight.values()) r.controller.abort();
    this.inflight.clear();
  }

  // One HTTP request for what `record` still lacks; its bytes go to onBytes as they come.
  async get(record, key) {
    const { start, end, controller } = record;
    this.stats.requests++;
    this.stats.inFlight++;
    try {
      const response = await fetch(this.url, { headers: { Range: `bytes=${start}-${end - 1}` }, signal: controller.signal });
      this.log.push({ start, end, stream: key, status: response.status, ms: performance.now() - this.stats.started });
      let offset = start;
      if (response.status === 206) {
        const m = /bytes (\d+)-(\d+)\/(\d+|\*)/.exec(response.headers.get('Content-Range') ?? '');
        if (!m || Number(m[1]) !== start) throw new Error(`bad Content-Range "${response.headers.get('Content-Range')}" for bytes ${start}-${end - 1}`);
        if (this.stats.rangeMode === 'unknown') this.stats.rangeMode = 'ranges';
      } else if (response.status === 200) {
        if (!this.readWholeFile(record, key)) return;
        offset = 0;
      } else {
        throw new Error(`HTTP ${response.status} ${response.statusText} for bytes ${start}-${end - 1}`);
      }
      await this.read(response, offset, record);
    } finally {
      this.stats.inFlight--;
    }
  }

  // A 200: the server ignores Range and this response is the whole file. The first one
  // is read (the others are cancelled, and it can no longer be by its key); a later one
  // for a stream is dropped. False when this response is not to be read.
  readWholeFile(record, key) {
    if (this.wholeFile) {
      if (key === null) return true;
      record.controller.abort();
      return false;
    }
    this.wholeFile = true;
    this.stats.rangeMode = 'whole file (server ignores Range)';
    for (const r of this.inflight.values()) if (r !== record) r.controller.abort();
    if (key !== null) this.inflight.delete(key);
    return true;
  }

  // The body, piece by piece; `record.start` follows, so that a retry resumes there.
  async read(response, offset, record) {
    const reader = response.body.getReader();
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      this.stats.bytesLoaded += value.length;
      this.onBytes(offset, value);
      offset += value.length;
      if (offset > record.start && offset <= record.end) record.start = offset;
    }
  }
}
