// PatchwaveLoader: streams a Patchwave bundle (.pwb) into a three.js Mesh that refines
// itself as bytes arrive. Decoding runs in Web Workers with the WebAssembly module.
//
//   const loader = new PatchwaveLoader()
//     .setWasmPath('/wasm/')                                   // index.mjs + dist/
//     .setDecoderPath('/three/examples/jsm/libs/draco/')        // Draco's decoder (base mesh)
//     .setWorkerLimit(2);
//   const model = await loader.loadAsync('model.pwb');         // resolves at the first render
//   scene.add(model);                                          // refines on its own
//   model.addEventListener('progress', () => console.log(model.stats));
//   ...
//   model.dispose(); loader.dispose();
//
// The model reads the camera it is rendered with (onBeforeRender) to choose what to fetch:
// see scheduler.js. Requests: one for header + index (a guess; a second only if the index
// is larger), one for the rest of the base, then stream prefixes, a few at a time, each
// read progressively and fed to the decoder as it arrives. If the server ignores Range
// (200), that one response is the whole file and is read progressively instead.
import {
  BufferAttribute, BufferGeometry, Color, DoubleSide, Frustum, Loader, Matrix4, Mesh,
  MeshLambertMaterial, Sphere, Box3, Vector2, Vector3,
} from 'three';
import { streamsOf, plan, culled } from './scheduler.js';

const HEADER_BYTES = 32;

export class PatchwaveLoader extends Loader {
  constructor(manager) {
    super(manager);
    this.wasmPath = new URL('./wasm/', import.meta.url).href;
    this.decoderPath = '';
    this.workerLimit = 2;
    this.workers = [];
    this.indexGuess = 2048;
    this.maxInFlight = 3;
    this.nextBundle = 1;
  }

  setWasmPath(path) { this.wasmPath = path; return this; }
  setDecoderPath(path) { this.decoderPath = path; return this; }
  setWorkerLimit(n) { this.workerLimit = Math.max(1, n | 0); return this; }
  // Bytes asked for by the first request (header + index, and the start of the base).
  setIndexGuess(bytes) { this.indexGuess = Math.max(HEADER_BYTES, bytes | 0); return this; }
  setMaxInFlight(n) { this.maxInFlight = Math.max(1, n | 0); return this; }

  // three.js Loader style: onLoad(model) at the first render (the base mesh); the model
  // then keeps refining. onProgress gets {loaded, total} of the bundle's bytes.
  load(url, onLoad, onProgress, onError) {
    const model = new PatchwaveModel(this, this.manager.resolveURL(this.path + url));
    this.manager.itemStart(url);
    let settled = false;
    const done = (error) => {
      if (settled) return;
      settled = true;
      if (error) {
        if (onError) onError(error); else console.error(error);
        this.manager.itemError(url);
      } else if (onLoad) onLoad(model);
      this.manager.itemEnd(url);
    };
    model.addEventListener('base', () => done());
    model.addEventListener('error', (e) => { if (e.fatal) done(e.error); });
    if (onProgress) model.addEventListener('progress', () => onProgress({ loaded: model.stats.bytesLoaded, total: model.stats.fileSize }));
    model.start();
    return model;
  }

  // A worker for a new bundle: the least busy one, a new one while under the limit.
  acquireWorker() {
    let pick = this.workers.reduce((a, w) => (!a || w.users < a.users ? w : a), null);
    if (!pick || (pick.users > 0 && this.workers.length < this.workerLimit)) {
      const worker = new Worker(new URL('./patchwave-worker.js', import.meta.url));
      pick = { worker, users: 0, listeners: new Map() };
      const started = performance.now();
      worker.onmessage = (event) => {
        if (event.data.type === 'ready') pick.readyMs = performance.now() - started;
        pick.listeners.get(event.data.bundle)?.(event.data);
      };
      worker.onerror = (event) => {
        for (const l of pick.listeners.values()) l({ type: 'error', message: `worker: ${event.message ?? 'failed to start'}` });
      };
      const decoderPath = this.decoderPath || new URL('./three/examples/jsm/libs/draco/', import.meta.url).href;
      worker.postMessage({
        type: 'init',
        wasmPath: new URL(this.wasmPath, location.href).href,
        dracoPath: new URL(decoderPath, location.href).href,
      });
      this.workers.push(pick);
    }
    pick.users++;
    return pick;
  }

  releaseWorker(w) { w.users--; }

  dispose() {
    for (const w of this.workers) w.worker.terminate();
    this.workers = [];
    return this;
  }
}

// A Patchwave surface being streamed. Events: 'bounds' {box}, 'index', 'base' (first render), 'geometry'
// (each new surface), 'change' (the surface moved: render again), 'progress' (bytes), 'streamerror' {stream, message}, 'error'
// {error, fatal}, 'complete' (nothing more to fetch for the current view).
export class PatchwaveModel extends Mesh {
  constructor(loader, url) {
    const geometry = new BufferGeometry();
    const material = new MeshLambertMaterial({ color: 0xffffff, vertexColors: true, side: DoubleSide });
    super(geometry, material);
    this.name = 'patchwave';
    this.loader = loader;
    this.url = url;
    this.id_ = loader.nextBundle++;
    this.index = null;
    this.streams = [];
    this.streamState = new Map();
    this.roi = new Set();
    this.suppressed = new Set();
    this.patchColors = false;
    this.errors = [];           // {stream, patches, message}
    this.history = [];          // per surface shown: {ms, bytes, faces, depth}
    this.requestLog = [];       // per request: {start, end, stream, status}
    this.maxDepth = Infinity;   // the finest level to show
    this.morphMs = 250;         // geomorph duration between two surfaces
    this.pixelThreshold = 0.5;
    this.stats = {
      bytesLoaded: 0, fileSize: 0, requests: 0, depth: -1, levels: 0, faces: 0, vertices: 0,
      decodeMs: 0, decodeMsTotal: 0, longestScriptMs: 0, bitsPerVertex: 0, firstRenderMs: 0, firstRenderBytes: 0,
      fullDetailMs: 0, started: 0, inFlight: 0, rangeMode: 'unknown',
    };
    this.inflight = new Map();  // stream id -> {controller, start, end}
    this.pending = [];          // bytes beyond the index that came before it was opened
    this.basePieces = null;
    this.baseSent = false;
    this.wholeFile = false;
    this.view = null;
    this.viewKey = '';
    this.morph = null;
    this.frame = 0;
    this.disposed = false;
    this.frustumCulled = false;
  }

  // ---- public controls -------------------------------------------------------------
  // The patches to refine first (a patch number, an array of them, or null for none).
  setROI(patches) {
    this.roi = new Set(patches == null ? [] : [].concat(patches));
    this.stats.roiRequestIndex = this.requestLog.length;  // requests made from here on
    this.abortUnwanted(true);
    this.pump();
    return this;
  }
  // Smooth patches (cluster 0) shown by subdivision only: their details are not fetched
  // and what arrived of them is set aside (and used again when switched off).
  setSmoothSubdivisionOnly(on) {
    return this.setSubdivisionOnly(on ? this.streams.filter((s) => s.cluster === 0).map((s) => s.id) : []);
  }
  // The streams (ids 'p<k>', 's<k>') whose details are set aside: their regions are drawn
  // by subdivision alone until they are left out of the list again.
  setSubdivisionOnly(streamIds) {
    this.suppressed = new Set(streamIds);
    this.post({ type: 'suppress', streams: [...this.suppressed] });
    this.abortUnwanted(true);
    this.pump();
    return this;
  }
  setPatchColors(on) {
    this.patchColors = !!on;
    this.updateColors();
    return this;
  }
  // The finest depth to show (0 = base; default all levels).
  setMaxDepth(depth) {
    this.maxDepth = depth;
    if (this.opening) this.post({ type: 'target', depth });
    return this;
  }
  // Ids of the streams the last view culls (outside the frustum or facing away).
  culledStreams() { return culled(this.streams, this.view); }

  // The patch under a raycast hit (an Intersection with this mesh), or -1.
  patchAt(hit) {
    const ids = this.geometry.getAttribute('patch');
    if (!hit || !hit.face || !ids) return -1;
    return ids.getX(hit.face.a);
  }

  // ---- streaming -------------------------------------------------------------------
  start() {
    this.stats.started = performance.now();
    this.worker = this.loader.acquireWorker();
    this.worker.listeners.set(this.id_, (m) => this.onWorker(m));
    this.fetchFirst();
  }

  post(message, transfer) {
    if (!this.worker || this.disposed) return;
    this.worker.worker.postMessage({ ...message, bundle: this.id_ }, transfer ?? []);
  }

  fail(error, fatal = true) {
    const e = error instanceof Error ? error : new Error(String(error));
    this.lastError = e.message;
    this.dispatchEvent({ type: 'error', error: e, fatal });
  }

  async fetchFirst() {
    try {
      await this.request(0, this.loader.indexGuess, null);
      // An index larger than the guess (many patches and seams): the mesh description at
      // its start names the base, so the base comes next and is shown at once, from Draco
      // alone; then the rest of the index.
      const have = this.contiguous();
      if (!this.opening && this.headerEnd && have < this.headerEnd) {
        const base = this.earlyBaseRange();
        if (base) {
          await this.request(base.offset, base.offset + base.length, null);
          const bytes = this.bytesFrom(base.offset, base.offset + base.length);
          // The rest of the index once the base is on screen: the worker could not open it
          // sooner anyway (it shows the base first), and the first frame needs no more bytes.
          const shown = new Promise((resolve) => { this.previewed = resolve; });
          this.post({ type: 'preview', bytes, crc32: base.crc32 }, [bytes.buffer]);
          await shown;
        }
        if (!this.opening) await this.request(this.contiguous(), this.headerEnd, null);
      }
      if (!this.opening) throw new Error(`${this.contiguous()} bytes do not hold the header and index`);
    } catch (error) {
      if (error.name !== 'AbortError') this.fail(new Error(`${this.url}: ${error.message}`));
    }
  }

  // Bytes known from the start of the file, among those kept before the index opened.
  contiguous() {
    let have = 0;
    for (const [o, b] of [...this.pending].sort((x, y) => x[0] - y[0])) if (o <= have) have = Math.max(have, o + b.length);
    return have;
  }

  bytesFrom(start, end) {
    const out = new Uint8Array(end - start);
    for (const [o, b] of this.pending) {
      const from = Math.max(start, o), to = Math.min(end, o + b.length);
      if (to > from) out.set(b.subarray(from - o, to - o), from - start);
    }
    return out;
  }

  // The base chunk's range from the index's fixed mesh description (header 32 bytes; the
  // base chunk's length and CRC at index bytes 16 and 20; it starts right after the
  // index), if those bytes are here and sound; the decoder checks everything again when
  // the index opens.
  earlyBaseRange() {
    const at = HEADER_BYTES + 16;
    if (!this.headerEnd || this.contiguous() < at + 8) return null;
    const view = new DataView(this.bytesFrom(0, at + 8).buffer);
    const offset = this.headerEnd;
    const length = view.getUint32(at, true);
    if (length < 8 || length > 64 << 20 || offset + length > this.stats.fileSize) return null;
    return { offset, length, crc32: view.getUint32(at + 4, true) };
  }

  tryOpen() {
    const have = this.contiguous();
    if (!this.headerEnd && have >= HEADER_BYTES) {
      const head = this.bytesFrom(0, HEADER_BYTES);
      const view = new DataView(head.buffer);
      if (view.getUint32(0, false) !== 0x50574156) {
        this.opening = true;
        return this.fail(new Error(`${this.url}: not a Patchwave bundle (no PWAV magic)`));
      }
      this.headerEnd = HEADER_BYTES + view.getUint32(12, true);
      this.stats.fileSize = Number(view.getBigUint64(20, true));
    }
    if (this.headerEnd && have >= this.headerEnd) {
      this.opening = true;
      const bytes = this.bytesFrom(0, this.headerEnd);
      this.post({ type: 'open', bytes, target: this.maxDepth }, [bytes.buffer]);
    }
  }

  // GET [start, end) (end exclusive); bytes go to deliver() as they arrive. Resolves when
  // the body is read (or the request aborted: rejects with AbortError).
  async request(start, end, streamId) {
    const controller = new AbortController();
    const record = { controller, start, end };
    if (streamId) this.inflight.set(streamId, record);
    this.stats.requests++;
    this.stats.inFlight++;
    try {
      const response = await fetch(this.url, {
        headers: { Range: `bytes=${start}-${end - 1}` },
        signal: controller.signal,
      });
      let offset = start;
      this.requestLog.push({ start, end, stream: streamId, status: response.status, ms: performance.now() - this.stats.started });
      if (response.status === 206) {
        const m = /bytes (\d+)-(\d+)\/(\d+|\*)/.exec(response.headers.get('Content-Range') ?? '');
        if (!m || Number(m[1]) !== start) throw new Error(`bad Content-Range "${response.headers.get('Content-Range')}" for bytes ${start}-${end - 1}`);
        if (this.stats.rangeMode === 'unknown') this.stats.rangeMode = 'ranges';
      } else if (response.status === 200) {
        // The server ignores Range: this response is the whole file. Read it all.
        if (!this.wholeFile) {
          this.wholeFile = true;
          this.stats.rangeMode = 'whole file (server ignores Range)';
          for (const [id, r] of this.inflight) if (r !== record) r.controller.abort();
        } else if (streamId) {
          controller.abort();
          return;
        }
        offset = 0;
        if (streamId) this.inflight.delete(streamId);
        streamId = null;
      } else {
        throw new Error(`HTTP ${response.status} ${response.statusText} for bytes ${start}-${end - 1}`);
      }
      const reader = response.body.getReader();
      for (;;) {
        const { done, value } = await reader.read();
        if (done) break;
        this.stats.bytesLoaded += value.length;
        this.timed(() => this.deliver(offset, value));
        offset += value.length;
      }
    } finally {
      this.stats.inFlight--;
      if (streamId && this.inflight.get(streamId) === record) this.inflight.delete(streamId);
    }
  }

  // Bytes [offset, offset + bytes.length) of the file, in whatever request they came.
  deliver(offset, bytes) {
    if (this.disposed) return;
    this.dispatchEvent({ type: 'progress' });
    if (!this.index) {
      // Before the index is open: keep everything; replayed once the streams are known.
      this.pending.push([offset, bytes.slice()]);
      if (!this.opening) this.tryOpen();
      return;
    }
    const end = offset + bytes.length;
    const base = this.baseRange;
    if (!this.baseSent && offset < base.offset + base.length && end > base.offset) {
      const have = this.basePieces.length;
      const from = base.offset + have;
      if (offset <= from && end > from) {
        const piece = bytes.subarray(from - offset, Math.min(bytes.length, base.offset + base.length - offset));
        this.basePieces = concat(this.basePieces, piece);
        if (this.basePieces.length === base.length) {
          this.baseSent = true;
          const copy = this.basePieces.slice();
          this.post({ type: 'base', bytes: copy }, [copy.buffer]);
          this.basePieces = null;
        }
      }
    }
    for (const s of this.streams) {
      const st = this.streamState.get(s.id);
      const from = s.offset + st.received;
      if (st.failed || st.received >= s.length || offset > from || end <= from) continue;
      const piece = bytes.slice(from - offset, Math.min(bytes.length, s.offset + s.length - offset));
      st.received += piece.length;
      const isEnd = st.received === s.length;
      if (!this.baseSent) {
        st.held.push([piece, isEnd]);  // the base first: the worker needs it before details
      } else this.post({ type: 'feed', stream: s.id, bytes: piece, end: isEnd }, [piece.buffer]);
    }
    if (this.baseSent) this.flushHeld();
  }

  flushHeld() {
    for (const s of this.streams) {
      const st = this.streamState.get(s.id);
      for (const [piece, isEnd] of st.held) this.post({ type: 'feed', stream: s.id, bytes: piece, end: isEnd }, [piece.buffer]);
      st.held = [];
    }
  }

  // The model's own main-thread work is timed: stats.longestScriptMs (its longest handler).
  timed(f) {
    const t = performance.now();
    try {
      return f();
    } finally {
      const ms = performance.now() - t;
      if (ms > this.stats.longestScriptMs) this.stats.longestScriptMs = ms;
    }
  }

  onWorker(m) {
    if (this.disposed) return;
    this.timed(() => this.handleWorker(m));
  }

  handleWorker(m) {
    switch (m.type) {
      case 'opened': {
        this.index = m.index;
        this.streams = streamsOf(m.index);
        for (const s of this.streams) this.streamState.set(s.id, { received: 0, failed: false, held: [] });
        const c = m.index.chunks[0];
        this.baseRange = { offset: c.offset, length: c.length };
        this.basePieces = new Uint8Array(0);
        this.stats.levels = m.index.levels;
        this.stats.fileSize = m.index.fileSize;
        if (!this.boundsSent) this.sendBounds(m.index.box);
        this.dispatchEvent({ type: 'index', index: m.index });
        const pending = this.pending;
        this.pending = [];
        for (const [offset, bytes] of pending) this.deliver(offset, bytes);
        // The rest of the base, unless the first response had it all (or the whole file comes).
        const have = this.basePieces ? this.basePieces.length : this.baseRange.length;
        if (!this.wholeFile && have < this.baseRange.length) {
          this.request(this.baseRange.offset + have, this.baseRange.offset + this.baseRange.length, null)
            .catch((e) => { if (e.name !== 'AbortError') this.fail(new Error(`${this.url}: base: ${e.message}`)); });
        }
        break;
      }
      case 'previewed':
        this.previewed?.();
        break;
      case 'based':
        this.stats.baseMs = m.ms;
        this.counts = m.counts;  // [vertices, faces] of each level
        break;
      case 'geometry':
        this.applyGeometry(m);
        break;
      case 'streamError': {
        const s = this.streams.find((x) => x.id === m.stream);
        const st = this.streamState.get(m.stream);
        if (st) st.failed = true;
        this.inflight.get(m.stream)?.controller.abort();
        const err = { stream: m.stream, patches: s ? s.patches : [], message: m.message };
        this.errors.push(err);
        this.updateColors();
        this.dispatchEvent({ type: 'streamerror', ...err });
        this.pump();
        break;
      }
      case 'error':
        this.previewed?.();
        this.fail(new Error(`${this.url}: ${m.stage ? `${m.stage}: ` : ''}${m.message}`), !this.stats.firstRenderMs);
        break;
      default:
        break;
    }
  }

  // The buffers are sized once for the finest level that will be shown; every surface
  // is written into them in place (levels are nested: a coarser level's vertices are a
  // prefix of the finer one's), and the draw range selects the level's faces.
  ensureCapacity(vertices, faces) {
    const g = this.geometry;
    if (this.capacity && this.capacity.vertices >= vertices && this.capacity.faces >= faces) return;
    const top = this.counts?.[Math.min(this.counts.length - 1, this.maxDepth)] ?? [vertices, faces];
    const v = Math.max(vertices, top[0]), f = Math.max(faces, top[1]);
    this.capacity = { vertices: v, faces: f };
    g.setIndex(new BufferAttribute(new Uint32Array(f * 3), 1));
    g.setAttribute('position', new BufferAttribute(new Float32Array(v * 3), 3));
    g.setAttribute('normal', new BufferAttribute(new Float32Array(v * 3), 3));
    g.setAttribute('color', new BufferAttribute(new Float32Array(v * 3), 3));
    g.setAttribute('patch', new BufferAttribute(new Uint16Array(v), 1));
  }

  // The model's box, known from the index or from the base shown before it: bounding
  // volumes, and a 'bounds' event (the viewer frames the camera on it once).
  sendBounds({ min, max }) {
    this.boundsSent = true;
    const box = new Box3(new Vector3(...min), new Vector3(...max));
    this.geometry.boundingBox = box;
    this.geometry.boundingSphere = box.getBoundingSphere(new Sphere());
    this.geometry.boundingSphere.radius *= 1.1;
    this.dispatchEvent({ type: 'bounds', box: { min: [...min], max: [...max] } });
  }

  applyGeometry(m) {
    const g = this.geometry;
    const n = m.vertexCount * 3;
    if (m.indices) {
      // A new depth: its faces and patch ids, and the morph from the coarser surface.
      if (m.parentEdges && this.shownVertices) {
        const shownP = g.attributes.position.array, shownN = g.attributes.normal.array;
        m.morphPositions = subdivide(shownP, this.shownVertices, m.parentEdges, m.vertexCount, false);
        m.morphNormals = subdivide(shownN, this.shownVertices, m.parentEdges, m.vertexCount, true);
      }
      this.ensureCapacity(m.vertexCount, m.faceCount);
      g.index.array.set(m.indices);
      markRange(g.index, m.indices.length);
      g.attributes.patch.array.set(m.patchIds);
      g.setDrawRange(0, m.indices.length);
      this.shownVertices = m.vertexCount;
      this.morph = m.morphPositions ? {
        fromP: m.morphPositions, fromN: m.morphNormals, toP: m.positions, toN: m.normals, t: 0,
      } : null;
      g.attributes.position.array.set(m.morphPositions ?? m.positions);
      g.attributes.normal.array.set(m.morphNormals ?? m.normals);
      this.updateColors();
    } else {
      // Same depth, better positions: morph from what is shown now.
      const p = g.attributes.position.array, nn = g.attributes.normal.array;
      this.morph = {
        fromP: p.slice(0, n), fromN: nn.slice(0, n), toP: m.positions, toN: m.normals, t: 0,
      };
    }
    markRange(g.attributes.position, n);
    markRange(g.attributes.normal, n);
    Object.assign(this.stats, {
      depth: m.depth, faces: m.faceCount, vertices: m.vertexCount, decodeMs: m.decodeMs,
      decodeMsTotal: this.stats.decodeMsTotal + m.decodeMs,
    });
    this.stats.bitsPerVertex = this.index?.inputVertices ? (8 * this.stats.bytesLoaded) / this.index.inputVertices : 0;
    if (!this.boundsSent) this.sendBounds(this.index ? this.index.box : boxOf(m.positions));
    if (!this.stats.firstRenderMs) {
      this.stats.firstRenderMs = performance.now() - this.stats.started;
      this.stats.firstRenderBytes = this.stats.bytesLoaded;
      this.stats.workerReadyMs = this.worker?.readyMs ?? 0;  // worker start: modules loaded
      this.dispatchEvent({ type: 'base' });
      this.flushHeld();
      this.pump();
    }
    this.history.push({ ms: performance.now() - this.stats.started, bytes: this.stats.bytesLoaded, faces: m.faceCount, depth: m.depth });
    this.dispatchEvent({ type: 'geometry' });
    this.animate();
    // The worker sends the next surface only once this one is shown.
    if (!m.preview) this.post({ type: 'ack' });
    this.pump();
    this.checkComplete();
  }

  updateColors() {
    const g = this.geometry;
    const color = g.getAttribute('color');
    const ids = g.getAttribute('patch');
    if (!color || !ids) return;
    const bad = new Set(this.errors.flatMap((e) => e.patches));
    // One colour a patch, computed once; then a plain copy per vertex.
    const palette = new Map();
    const c = new Color();
    const colourOf = (p) => {
      let rgb = palette.get(p);
      if (!rgb) {
        if (bad.has(p)) c.setRGB(0.9, 0.25, 0.2);
        else if (this.patchColors) c.setHSL(((p * 0.618034) % 1), 0.55, this.roi.has(p) ? 0.7 : 0.55);
        else if (this.roi.has(p)) c.setRGB(1, 0.93, 0.75);
        else c.setRGB(0.85, 0.85, 0.85);
        palette.set(p, (rgb = [c.r, c.g, c.b]));
      }
      return rgb;
    };
    const a = color.array, id = ids.array;
    const shown = this.shownVertices ?? 0;
    for (let v = 0, last = -1, rgb = null; v < shown; v++) {
      if (id[v] !== last) rgb = colourOf((last = id[v]));
      a[v * 3] = rgb[0]; a[v * 3 + 1] = rgb[1]; a[v * 3 + 2] = rgb[2];
    }
    markRange(color, shown * 3);
    markRange(ids, shown);
  }

  // Geomorph and scheduling run on their own animation frames, between renders.
  animate() {
    if (this.frame || this.disposed || typeof requestAnimationFrame === 'undefined') return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      this.timed(() => this.step());
    });
  }

  step() {
    const m = this.morph;
    if (m) {
      const now = performance.now();
      m.began ??= now;
      m.t = this.morphMs > 0 ? Math.min(1, (now - m.began) / this.morphMs) : 1;
      const s = m.t * m.t * (3 - 2 * m.t);
      const g = this.geometry;
      const p = g.attributes.position.array, n = g.attributes.normal.array;
      const count = m.toP.length;
      for (let i = 0; i < count; i++) {
        p[i] = m.fromP[i] + (m.toP[i] - m.fromP[i]) * s;
        n[i] = m.fromN[i] + (m.toN[i] - m.fromN[i]) * s;
      }
      markRange(g.attributes.position, count);
      markRange(g.attributes.normal, count);
      if (m.t >= 1) this.morph = null;
      this.dispatchEvent({ type: 'change' });
    }
    if (this.morph) this.animate();
    this.checkComplete();
  }

  // The camera the model was last drawn with: the scheduler's view.
  onBeforeRender(renderer, scene, camera) {
    if (!this.index) return;
    const size = renderer.getSize(_size);
    camera.updateMatrixWorld();
    _inverse.copy(this.matrixWorld).invert();
    // Work in the model's own coordinates (the index's boxes).
    _matrix.multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse).multiply(this.matrixWorld);
    _frustum.setFromProjectionMatrix(_matrix);
    _eye.setFromMatrixPosition(camera.matrixWorld).applyMatrix4(_inverse);
    const scale = this.matrixWorld.getMaxScaleOnAxis();
    const fov = camera.isPerspectiveCamera ? (camera.fov * Math.PI) / 180 : Math.PI / 4;
    const focalPx = (size.y / 2 / Math.tan(fov / 2)) * scale;
    const key = `${_eye.x.toFixed(3)},${_eye.y.toFixed(3)},${_eye.z.toFixed(3)},${_matrix.elements.map((x) => x.toFixed(3)).join()},${size.x}x${size.y}`;
    if (key === this.viewKey) return;
    this.viewKey = key;
    this.view = {
      eye: _eye.toArray(), focalPx,
      planes: _frustum.planes.map((p) => [p.normal.x, p.normal.y, p.normal.z, p.constant]),
    };
    this.abortUnwanted(false);
    this.pump();
  }

  ranked() {
    if (!this.view) return [];
    return plan(this.streams, this.stateForPlan(), {
      ...this.view, roi: this.roi, suppressed: this.suppressed, pixelThreshold: this.pixelThreshold,
    });
  }

  stateForPlan() {
    const state = new Map();
    for (const [id, st] of this.streamState) state.set(id, { received: st.received, failed: st.failed, busy: this.inflight.has(id) });
    return state;
  }

  // The view changed: cancel requests for streams that are no longer among the first
  // few wanted (what they already delivered is kept: decoding resumes from there).
  abortUnwanted(roiChanged) {
    if (this.wholeFile || !this.inflight.size) return;
    const top = new Set(this.ranked().slice(0, this.loader.maxInFlight).map((w) => w.stream.id));
    for (const [id, r] of this.inflight) {
      if (!top.has(id) || (roiChanged && this.roi.size && !this.streams.find((s) => s.id === id).patches.some((p) => this.roi.has(p)))) {
        r.controller.abort();
        this.inflight.delete(id);
        this.stats.aborted = (this.stats.aborted ?? 0) + 1;
      }
    }
  }

  // Starts requests while fewer than maxInFlight are open.
  pump() {
    if (this.disposed || this.wholeFile || !this.baseSent || !this.stats.firstRenderMs || !this.view) return;
    if (this.maxDepth <= 0) return;  // the base alone is shown: details would not be used
    const wanted = this.ranked().filter((w) => !w.busy);
    // While a region of interest is still loading, fetch nothing else.
    const roiPending = this.roi.size && this.ranked().some((w) => w.roi);
    for (const w of wanted) {
      if (this.inflight.size >= this.loader.maxInFlight) break;
      if (roiPending && !w.roi) break;
      const s = w.stream;
      const st = this.streamState.get(s.id);
      this.request(s.offset + w.start, s.offset + w.end, s.id).then(() => {
        st.retries = 0;
        this.pump();
      }, (error) => {
        if (error.name === 'AbortError') return;
        st.retries = (st.retries ?? 0) + 1;
        if (st.retries > 3) {
          st.failed = true;
          const err = { stream: s.id, patches: s.patches, message: `network: ${error.message}` };
          this.errors.push(err);
          this.updateColors();
          this.dispatchEvent({ type: 'streamerror', ...err });
        } else {
          this.dispatchEvent({ type: 'error', error: new Error(`${this.url}: ${s.id}: ${error.message} (retrying)`), fatal: false });
          setTimeout(() => this.pump(), 250 * 2 ** st.retries);
          return;
        }
        this.pump();
      });
    }
    this.checkComplete();
  }

  // Nothing in flight, nothing wanted, no morph running, at the finest depth.
  checkComplete() {
    if (this.stats.fullDetailMs || !this.stats.firstRenderMs || this.morph) return;
    if (this.stats.depth < this.stats.levels) return;
    if (this.wholeFile) {
      if (this.stats.bytesLoaded < this.stats.fileSize || this.stats.inFlight) return;
    } else if (this.inflight.size || this.stats.inFlight || !this.view || this.ranked().length) return;
    this.stats.fullDetailMs = performance.now() - this.stats.started;
    this.stats.fullDetailBytes = this.stats.bytesLoaded;
    this.dispatchEvent({ type: 'complete' });
  }

  dispose() {
    this.disposed = true;
    for (const r of this.inflight.values()) r.controller.abort();
    this.inflight.clear();
    if (this.frame) cancelAnimationFrame(this.frame);
    if (this.worker) {
      this.worker.worker.postMessage({ type: 'close', bundle: this.id_ });
      this.worker.listeners.delete(this.id_);
      this.loader.releaseWorker(this.worker);
      this.worker = null;
    }
    this.geometry.dispose();
    this.material.dispose();
  }
}

// The shown surface (its first `count` vertices) one level finer: each new vertex at the
// midpoint of its parent edge (the odd vertex of edge e is vertex count + e).
function subdivide(values, count, edges, vertices, normalise) {
  const out = new Float32Array(vertices * 3);
  out.set(values.subarray(0, count * 3));
  for (let e = 0, o = count * 3; e < edges.length && o < out.length; e += 2, o += 3) {
    const a = edges[e] * 3, b = edges[e + 1] * 3;
    let x = (values[a] + values[b]) * 0.5, y = (values[a + 1] + values[b + 1]) * 0.5, z = (values[a + 2] + values[b + 2]) * 0.5;
    if (normalise) {
      const l = Math.hypot(x, y, z) || 1;
      x /= l; y /= l; z /= l;
    }
    out[o] = x; out[o + 1] = y; out[o + 2] = z;
  }
  return out;
}

function boxOf(positions) {
  const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) for (let k = 0; k < 3; k++) {
    min[k] = Math.min(min[k], positions[i + k]);
    max[k] = Math.max(max[k], positions[i + k]);
  }
  return { min, max };
}

// Upload only the part of a buffer in use.
function markRange(attribute, count) {
  attribute.clearUpdateRanges();
  attribute.addUpdateRange(0, count);
  attribute.needsUpdate = true;
}

function concat(a, b) {
  if (!a || !a.length) return b.slice();
  const out = new Uint8Array(a.length + b.length);
  out.set(a);
  out.set(b, a.length);
  return out;
}

const _size = new Vector2();
const _matrix = new Matrix4();
const _inverse = new Matrix4();
const _frustum = new Frustum();
const _eye = new Vector3();
