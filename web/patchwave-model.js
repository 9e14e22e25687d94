// PatchwaveModel: a three.js Mesh showing a Patchwave surface as it streams. It reads the
// camera it is drawn with (onBeforeRender) and lets the scheduler (scheduler.js) choose
// which stream prefixes to fetch; a RangeFetcher (range-fetcher.js) brings their bytes,
// a StreamAssembler (stream-assembler.js) puts them in order, a DecoderChannel
// (decoder-channel.js) takes them to the worker, whose surfaces the model shows: one
// buffer set sized for the finest level, a geomorph between two surfaces, a colour per
// patch. Made by PatchwaveLoader.load().
//
// Requests: one for header + index (the `indexGuess` setting; when the module says the
// index is longer, the base first if the index's first bytes name it, then the rest),
// one for the rest of the base, then stream prefixes, a few at a time, each read
// progressively and fed to the decoder as it arrives. If the server ignores Range (200),
// that one response is the whole file and is read progressively instead.
//
// The exact tail (the input mesh through Draco, last in the file) is fetched when the
// model is asked for it (setExact, the `exact` setting) or, by default, once every stream
// the view wants is in and the remesh's error, projected, is still above pixelThreshold;
// then it replaces the streams' surface (no patches: patch colours and the region of
// interest are off while it is shown).
//
// Events: 'bounds' {box}, 'index', 'base' (first render), 'geometry' (each new surface),
// 'change' (the surface moved: render again), 'progress' (bytes), 'streamerror' {stream,
// patches, message}, 'exact' (the exact mesh is shown), 'exacterror' {message}, 'error'
// {error, fatal}, 'complete' (nothing more to fetch for the current view).
import {
  BufferAttribute, BufferGeometry, Color, DoubleSide, Frustum, Matrix4, Mesh,
  MeshLambertMaterial, Sphere, Box3, Vector2, Vector3,
} from 'three';
import { streamsOf, plan, culled, errorAt } from './scheduler.js';
import { choiceOf } from './settings.js';
import { RangeFetcher } from './range-fetcher.js';
import { DecoderChannel } from './decoder-channel.js';
import { StreamAssembler } from './stream-assembler.js';

export class PatchwaveModel extends Mesh {
  constructor(loader, url) {
    super(new BufferGeometry(), new MeshLambertMaterial({ vertexColors: true, side: DoubleSide }));
    this.name = 'patchwave';
    this.loader = loader;
    this.url = url;
    this.bundleId = loader.nextBundle++;
    this.settings = { ...loader.settings };
    this.maxDepth = this.settings.maxDepth;              // the finest level to show
    this.morphMs = this.settings.morphMs;                // geomorph duration between two surfaces
    this.pixelThreshold = this.settings.pixelThreshold;  // stop refining below this error on screen
    this.exactMode = this.settings.exact;                // 'auto' | 'always' | 'never'
    this.exactRequested = false;  // the exact tail is wanted: fetched, or on its way to the worker
    this.exactChunk = null;       // its bytes once whole (kept: shown again after 'never')
    this.exactShown = false;      // the exact mesh is the surface on screen
    this.exactFailed = false;     // it was damaged, or the network would not bring it
    this.index = null;
    this.streams = [];          // the scheduler's records (scheduler.js streamsOf)
    this.roi = new Set();
    this.suppressed = new Set();
    this.patchColors = false;
    this.errors = [];           // {stream, patches, message}
    this.history = [];          // per surface shown: {ms, bytes, faces, depth}
    this.stats = {
      bytesLoaded: 0, fileSize: 0, requests: 0, depth: -1, levels: 0, faces: 0, vertices: 0,
      decodeMs: 0, decodeMsTotal: 0, longestScriptMs: 0, bitsPerVertex: 0, firstRenderMs: 0, firstRenderBytes: 0,
      fullDetailMs: 0, started: 0, inFlight: 0, rangeMode: 'unknown', exact: false,
    };
    this.fetcher = new RangeFetcher(url, this.settings, {
      stats: this.stats,
      onBytes: (offset, bytes) => this.timed(() => this.deliver(offset, bytes)),
      onRetry: (error, key) => this.dispatchEvent({ type: 'error', error: new Error(`${url}: ${key}: ${error.message} (retrying)`), fatal: false }),
    });
    this.assembler = new StreamAssembler();
    this.channel = null;        // to the worker, from start()
    this.prefix = null;         // what the module last read from the first bytes (bundlePrefix)
    this.prefixBytes = 0;       // how many first bytes it read them from
    this.probing = null;        // the question about them being answered
    this.prefixFailure = null;  // the module's refusal of them (not a bundle, a damaged header)
    this.opening = false;       // header and index went to the worker
    this.counts = null;         // [vertices, faces] of each level, once the base is set
    this.capacity = null;       // {vertices, faces} the buffers hold
    this.shownVertices = 0;
    this.boundsSent = false;
    this.view = null;
    this.viewKey = '';
    this.morph = null;
    this.frame = 0;
    this.disposed = false;
    this.frustumCulled = false;
  }

  // ---- public controls -------------------------------------------------------------
  // The exact mesh: 'always' (or true), 'never' (or false), 'auto' (the `exact` setting's
  // default: when the view needs more than the remesh holds). See the top of this file.
  setExact(mode) {
    this.exactMode = choiceOf('exact', mode);
    if (this.exactMode === 'never' && (this.exactShown || this.exactRequested)) {
      // Back to the streams' surface: the worker sends it again, at the depth shown.
      this.exactRequested = false;
      this.fetcher.abort('exact', false);
      if (this.exactShown) this.channel?.progressive();
      this.exactShown = false;
      this.stats.exact = this.index?.exact?.kind === 'base';
      this.stats.fullDetailMs = 0;
    }
    this.pump();
    this.checkComplete();
    return this;
  }
  // The bundle ends with an exact tail.
  get hasExactTail() { return this.index?.exact?.kind === 'tail'; }

  // The patches to refine first (a patch number, an array of them, or null for none).
  // Off while the exact mesh is shown (it has no patches).
  setROI(patches) {
    if (this.exactShown) return this;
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
    this.channel?.suppress(this.streams.filter((s) => this.suppressed.has(s.id)).map((s) => s.stream));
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
    if (this.opening) this.channel?.target(depth);
    return this;
  }
  // Ids of the streams the last view culls (outside the frustum or facing away).
  culledStreams() { return culled(this.streams, this.view); }
  // Per request: {start, end, stream, status, ms}.
  get requestLog() { return this.fetcher.log; }
  // Bytes of a stream (its id) that have arrived.
  received(id) {
    const s = this.streams.find((x) => x.id === id);
    return s ? this.assembler.received[s.stream] : 0;
  }

  // The patch under a raycast hit (an Intersection with this mesh), or -1 (also while the
  // exact mesh is shown).
  patchAt(hit) {
    const ids = this.geometry.getAttribute('patch');
    if (!hit || !hit.face || !ids || this.exactShown) return -1;
    return ids.getX(hit.face.a);
  }

  // ---- streaming -------------------------------------------------------------------
  start() {
    this.stats.started = performance.now();
    this.channel = new DecoderChannel(this.loader.acquireWorker(), this.bundleId, {
      opened: (m) => this.timed(() => this.onOpened(m)),
      based: (m) => { this.stats.baseMs = m.ms; this.counts = m.counts; },
      geometry: (m) => this.timed(() => this.applyGeometry(m)),
      streamError: (m) => this.timed(() => this.onStreamError(m)),
      exactError: (m) => this.timed(() => this.failExact(m.message)),
      error: (m) => this.fail(new Error(`${this.url}: ${m.stage ? `${m.stage}: ` : ''}${m.message}`), !this.stats.firstRenderMs),
    });
    this.fetchFirst();
  }

  fail(error, fatal = true) {
    if (this.disposed) return;
    const e = error instanceof Error ? error : new Error(String(error));
    this.dispatchEvent({ type: 'error', error: e, fatal });
  }

  // Header and index, from the first request and what the module reads in it: more
  // first bytes while it lacks the header; the base first when the index is longer and
  // its first bytes name the base (shown from Draco alone, its CRC checked); then the
  // rest of the index. The worker opens it as soon as its bytes are all here (deliver).
  async fetchFirst() {
    try {
      let asked = this.settings.indexGuess;
      await this.fetcher.fetch(0, asked);
      let prefix = await this.readPrefix();
      while (!this.opening && !prefix.headerAndIndexSize) {
        const have = this.assembler.contiguous();
        if (have < asked) throw new Error(`${have} bytes do not hold the header and index`);
        await this.fetcher.fetch(have, (asked = prefix.needed));
        prefix = await this.readPrefix();
      }
      if (!this.opening && prefix.base) await this.showBaseEarly(prefix.base);
      if (!this.opening) await this.fetcher.fetch(this.assembler.contiguous(), prefix.headerAndIndexSize);
      if (!this.opening) throw new Error(`${this.assembler.contiguous()} bytes do not hold the header and index`);
    } catch (error) {
      if (error.name !== 'AbortError') this.fail(new Error(`${this.url}: ${error.message}`));
    }
  }

  // The base chunk before the rest of the index: the worker draws it if its CRC holds.
  // The rest of the index comes once the base is on screen: the worker could not open
  // it sooner anyway (it shows the base first), and the first frame needs no more bytes.
  async showBaseEarly(base) {
    await this.fetcher.fetch(base.offset, base.offset + base.length);
    await this.channel.preview(this.assembler.bytesFrom(base.offset, base.offset + base.length), base.crc32);
  }

  // What the module reads in the first bytes kept so far (asked again only when more of
  // them are here and the last answer wanted more).
  async readPrefix() {
    while (this.probing) await this.probing;
    if (this.prefixFailure) throw this.prefixFailure;
    const have = this.assembler.contiguous();
    if (!this.prefix || (have > this.prefixBytes && this.prefix.needed > this.prefixBytes)) {
      this.probing = this.channel.probe(this.assembler.bytesFrom(0, have)).then((prefix) => {
        this.prefix = prefix;
        this.prefixBytes = have;
        if (prefix.fileSize) this.stats.fileSize = prefix.fileSize;
      }, (error) => {
        this.prefixFailure = error;
      }).finally(() => { this.probing = null; });
      await this.probing;
      if (this.prefixFailure) throw this.prefixFailure;
      this.tryOpen();
    }
    return this.prefix;
  }

  // Header and index to the worker once all their bytes are here.
  tryOpen() {
    const end = this.prefix?.headerAndIndexSize;
    if (this.opening || !end || this.assembler.contiguous() < end) return;
    this.opening = true;
    this.channel.open(this.assembler.bytesFrom(0, end), this.maxDepth);
  }

  // Bytes [offset, offset + bytes.length) of the file, in whatever request they came.
  deliver(offset, bytes) {
    if (this.disposed) return;
    this.dispatchEvent({ type: 'progress' });
    const { base, feeds, exact } = this.assembler.take(offset, bytes);
    if (!this.assembler.known) {
      // Before the index is open (the response that brings it may be the whole file).
      if (this.prefix?.headerAndIndexSize) this.tryOpen();
      else if (!this.probing) this.readPrefix().catch(() => {});  // fetchFirst reports it
      return;
    }
    if (base) this.channel.setBase(base);
    for (const f of feeds) this.channel.feed(f.stream, f.bytes, f.end);
    if (exact) {
      this.exactChunk = exact;
      if (this.exactRequested) this.sendExact();
      else this.checkComplete();  // the whole file came: the tail is there if wanted
    }
  }

  // The index is open: the streams are known, the bytes kept meanwhile are handed on, and
  // the rest of the base is fetched (unless the first response had it, or the whole file comes).
  onOpened({ index, baseRange }) {
    this.index = index;
    this.streams = streamsOf(index);
    this.stats.levels = index.levels;
    this.stats.fileSize = index.fileSize;
    if (!this.boundsSent) this.sendBounds(index.box);
    this.stats.exact = index.exact?.kind === 'base';  // an exact-only bundle: its base is the exact mesh
    this.dispatchEvent({ type: 'index', index });
    const tail = this.hasExactTail ? { offset: index.exact.offset, length: index.exact.length } : null;
    for (const [offset, bytes] of this.assembler.setTable(baseRange, this.streams, tail)) this.deliver(offset, bytes);
    const have = this.assembler.baseHave;
    if (!this.fetcher.wholeFile && have < baseRange.length) {
      this.fetcher.fetch(baseRange.offset + have, baseRange.offset + baseRange.length)
        .catch((e) => { if (e.name !== 'AbortError') this.fail(new Error(`${this.url}: base: ${e.message}`)); });
    }
  }

  // A stream the decoder found damaged, or the network would not bring: given up, its
  // region drawn without its details (red), the others go on.
  failStream(s, message) {
    this.assembler.fail(s.stream);
    this.fetcher.abort(s.id, false);
    const err = { stream: s.id, patches: s.patches, message };
    this.errors.push(err);
    this.updateColors();
    this.dispatchEvent({ type: 'streamerror', ...err });
    this.pump();
  }

  onStreamError(m) {
    const s = this.streams.find((x) => x.stream === m.stream);
    if (s) this.failStream(s, m.message);
  }

  // ---- the exact tail ----------------------------------------------------------------
  // Whether the exact mesh is wanted now: always, or (auto) once every stream is in and
  // the view still needs more than the streams' surface holds.
  exactWanted() {
    if (!this.hasExactTail || this.exactMode === 'never' || this.exactFailed) return false;
    return this.exactMode === 'always' || (this.streamsIn() && this.residualErrorPx() > this.pixelThreshold);
  }

  // The error of the streams' surface against the input, projected at the model's nearest
  // distance: the remesh's error and what the visible streams still lack (squares add).
  residualErrorPx() {
    if (!this.view) return Infinity;
    const hidden = new Set(this.culledStreams());
    let squared = (this.index.remeshRms ?? 0) ** 2;
    for (const s of this.streams) if (!hidden.has(s.id)) squared += errorAt(s, this.assembler.received[s.stream]) ** 2;
    const { min, max } = this.index.box;
    const c = [0, 1, 2].map((i) => (min[i] + max[i]) / 2);
    const r = Math.hypot(...[0, 1, 2].map((i) => (max[i] - min[i]) / 2));
    const dist = Math.max(1e-9, Math.hypot(...[0, 1, 2].map((i) => c[i] - this.view.eye[i])) - r);
    return (Math.sqrt(squared) * this.view.focalPx) / dist;
  }

  // Fetches the exact tail when it is wanted (once); it goes to the worker once whole.
  maybeFetchExact() {
    if (this.exactShown || this.exactRequested || !this.exactWanted()) return;
    this.exactRequested = true;
    if (this.exactChunk) return this.sendExact();
    if (this.fetcher.wholeFile) return;  // it comes with the rest (deliver sends it)
    const { offset, length } = this.index.exact;
    this.fetcher.fetch(offset + this.assembler.exactHave, offset + length, { key: 'exact', retry: true }).catch((error) => {
      if (error.name !== 'AbortError') this.failExact(`network: ${error.message}`);
    });
  }

  sendExact() {
    if (this.exactMode !== 'never') this.channel.exact(this.exactChunk.slice());
  }

  // A damaged exact tail costs only the tail: the streams' surface stays.
  failExact(message) {
    this.exactFailed = true;
    this.exactRequested = false;
    this.errors.push({ stream: 'exact', patches: [], message });
    this.dispatchEvent({ type: 'exacterror', message });
    this.pump();
  }

  // The exact mesh from the worker: its own faces in the buffers, no morph (the
  // connectivity is the input's), one colour.
  applyExact(m) {
    this.channel.ack();
    if (this.exactMode === 'never') {  // set aside meanwhile
      this.channel.progressive();
      return;
    }
    const g = this.geometry;
    this.setFaces(m);
    this.morph = null;
    g.attributes.position.array.set(m.positions);
    g.attributes.normal.array.set(m.normals);
    markRange(g.attributes.position, m.positions.length);
    markRange(g.attributes.normal, m.normals.length);
    this.exactShown = true;
    this.stats.exact = true;
    this.updateColors();
    this.noteSurface(m);
    this.dispatchEvent({ type: 'exact' });
    this.dispatchEvent({ type: 'change' });
    this.checkComplete();
  }

  // The model's own main-thread work is timed: stats.longestScriptMs (its longest handler).
  timed(f) {
    if (this.disposed) return undefined;
    const t = performance.now();
    try {
      return f();
    } finally {
      const ms = performance.now() - t;
      if (ms > this.stats.longestScriptMs) this.stats.longestScriptMs = ms;
    }
  }

  // ---- the surface -----------------------------------------------------------------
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

  // A surface with faces of its own (a new depth, the exact mesh): buffers that hold it,
  // its faces, patch ids and draw range.
  setFaces(m) {
    const g = this.geometry;
    this.ensureCapacity(m.vertexCount, m.faceCount);
    g.index.array.set(m.indices);
    markRange(g.index, m.indices.length);
    g.attributes.patch.array.set(m.patchIds);
    g.setDrawRange(0, m.indices.length);
    this.shownVertices = m.vertexCount;
  }

  // A surface from the worker: a new depth (faces, patch ids, the morph from the coarser
  // surface), or better positions at the same depth (a morph from what is shown now).
  applyGeometry(m) {
    if (m.exact) return this.applyExact(m);
    if (this.exactShown) return this.channel.ack();  // sent before the exact mesh: stale
    const g = this.geometry;
    const n = m.vertexCount * 3;
    if (m.indices) {
      const from = m.parentEdges && this.shownVertices ? {
        p: subdivide(g.attributes.position.array, this.shownVertices, m.parentEdges, m.vertexCount, false),
        n: subdivide(g.attributes.normal.array, this.shownVertices, m.parentEdges, m.vertexCount, true),
      } : null;
      this.setFaces(m);
      this.morph = from ? { fromP: from.p, fromN: from.n, toP: m.positions, toN: m.normals, t: 0 } : null;
      g.attributes.position.array.set(from?.p ?? m.positions);
      g.attributes.normal.array.set(from?.n ?? m.normals);
      this.updateColors();
    } else {
      const p = g.attributes.position.array, nn = g.attributes.normal.array;
      this.morph = { fromP: p.slice(0, n), fromN: nn.slice(0, n), toP: m.positions, toN: m.normals, t: 0 };
    }
    markRange(g.attributes.position, n);
    markRange(g.attributes.normal, n);
    this.noteSurface(m);
    this.animate();
    // The worker sends the next surface only once this one is shown.
    if (!m.preview) this.channel.ack();
    this.pump();
    this.checkComplete();
  }

  // Stats and events of a surface shown; the first one is the first render.
  noteSurface(m) {
    Object.assign(this.stats, {
      depth: m.depth, faces: m.faceCount, vertices: m.vertexCount, decodeMs: m.decodeMs,
      decodeMsTotal: this.stats.decodeMsTotal + m.decodeMs,
    });
    this.stats.bitsPerVertex = this.index?.inputVertices ? (8 * this.stats.bytesLoaded) / this.index.inputVertices : 0;
    if (!this.boundsSent) this.sendBounds(this.index ? this.index.box : boxOf(m.positions));
    if (!this.stats.firstRenderMs) {
      this.stats.firstRenderMs = performance.now() - this.stats.started;
      this.stats.firstRenderBytes = this.stats.bytesLoaded;
      this.stats.workerReadyMs = this.channel.readyMs;  // worker start: modules loaded
      this.dispatchEvent({ type: 'base' });
      this.pump();
    }
    this.history.push({ ms: performance.now() - this.stats.started, bytes: this.stats.bytesLoaded, faces: m.faceCount, depth: m.depth });
    this.dispatchEvent({ type: 'geometry' });
  }

  updateColors() {
    const g = this.geometry;
    const color = g.getAttribute('color');
    const ids = g.getAttribute('patch');
    if (!color || !ids) return;
    const bad = new Set(this.exactShown ? [] : this.errors.flatMap((e) => e.patches));
    // One colour a patch, computed once; then a plain copy per vertex.
    const palette = new Map();
    const c = new Color();
    const colourOf = (p) => {
      let rgb = palette.get(p);
      if (!rgb) {
        if (this.exactShown) c.setRGB(0.85, 0.85, 0.85);  // no patches: one colour
        else if (bad.has(p)) c.setRGB(0.9, 0.25, 0.2);
        else if (this.patchColors) c.setHSL(((p * 0.618034) % 1), 0.55, this.roi.has(p) ? 0.7 : 0.55);
        else if (this.roi.has(p)) c.setRGB(1, 0.93, 0.75);
        else c.setRGB(0.85, 0.85, 0.85);
        palette.set(p, (rgb = [c.r, c.g, c.b]));
      }
      return rgb;
    };
    const a = color.array, id = ids.array;
    const shown = this.shownVertices;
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

  // ---- what to fetch ---------------------------------------------------------------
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
    const { minRequest, maxRequest } = this.settings;
    return plan(this.streams, this.planState(), {
      ...this.view, roi: this.roi, suppressed: this.suppressed, pixelThreshold: this.pixelThreshold,
    }, { minRequest, maxRequest });
  }

  // Each stream's bytes received, whether it was given up, whether a request is open.
  planState() {
    const state = new Map();
    for (const s of this.streams) {
      state.set(s.id, { received: this.assembler.received[s.stream], failed: this.assembler.failed[s.stream], busy: this.fetcher.busy(s.id) });
    }
    return state;
  }

  // The view changed: cancel requests for streams that are no longer among the first
  // few wanted (what they already delivered is kept: decoding resumes from there).
  abortUnwanted(roiChanged) {
    if (this.fetcher.wholeFile || !this.fetcher.inflight.size) return;
    const top = new Set(this.ranked().slice(0, this.settings.maxInFlight).map((w) => w.stream.id));
    for (const id of [...this.fetcher.inflight.keys()]) {
      const outsideRoi = roiChanged && this.roi.size && !this.streams.find((s) => s.id === id).patches.some((p) => this.roi.has(p));
      if (!top.has(id) || outsideRoi) this.fetcher.abort(id);
    }
  }

  // Starts requests while fewer than maxInFlight are open.
  pump() {
    if (this.disposed || this.fetcher.wholeFile || !this.assembler.baseDone || !this.stats.firstRenderMs || !this.view) return;
    this.maybeFetchExact();
    // The base alone is shown, or the exact mesh will be: details would not be used.
    if (this.maxDepth <= 0 || this.exactShown || (this.exactRequested && this.exactMode === 'always')) {
      this.checkComplete();
      return;
    }
    const ranked = this.ranked();
    // While a region of interest is still loading, fetch nothing else.
    const roiPending = this.roi.size && ranked.some((w) => w.roi);
    for (const w of ranked.filter((x) => !x.busy)) {
      if (this.fetcher.inflight.size >= this.settings.maxInFlight) break;
      if (roiPending && !w.roi) break;
      const s = w.stream;
      this.fetcher.fetch(s.offset + w.start, s.offset + w.end, { key: s.id, retry: true }).then(() => this.pump(), (error) => {
        if (error.name !== 'AbortError') this.failStream(s, `network: ${error.message}`);
      });
    }
    this.checkComplete();
  }

  // Every stream the view wants is in: nothing in flight, nothing wanted, at the finest depth.
  streamsIn() {
    if (this.stats.depth < this.stats.levels) return false;
    if (this.fetcher.wholeFile) return this.stats.bytesLoaded >= this.stats.fileSize && !this.stats.inFlight;
    return !(this.fetcher.inflight.size || this.stats.inFlight || !this.view || this.ranked().length);
  }

  // Nothing in flight, nothing wanted, no morph running, at the finest depth; and the
  // exact mesh shown if it is wanted (the view may want it only now).
  checkComplete() {
    if (this.stats.fullDetailMs || !this.stats.firstRenderMs || this.morph) return;
    if (this.exactShown) {
      if (this.fetcher.inflight.size || this.stats.inFlight) return;
    } else {
      if (!this.streamsIn() && !(this.exactRequested && this.exactMode === 'always')) return;
      this.maybeFetchExact();
      if (this.exactRequested) return;  // complete once it is shown
    }
    this.stats.fullDetailMs = performance.now() - this.stats.started;
    this.stats.fullDetailBytes = this.stats.bytesLoaded;
    this.dispatchEvent({ type: 'complete' });
  }

  dispose() {
    this.disposed = true;
    this.fetcher.close();
    if (this.frame) cancelAnimationFrame(this.frame);
    if (this.channel && !this.channel.closed) {
      this.channel.close();
      this.loader.releaseWorker(this.channel.slot);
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

const _size = new Vector2();
const _matrix = new Matrix4();
const _inverse = new Matrix4();
const _frustum = new Frustum();
const _eye = new Vector3();
