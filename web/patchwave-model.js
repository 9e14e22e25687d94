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
// the view wants is in and the bound on how far the streams' surface lies from the input
// (the remesh's Hausdorff distance and what the visible streams still lack), projected,
// is still above pixelThreshold; then it replaces the streams' surface at once (no
// morph: another connectivity; no patches: patch colours and the region of interest are
// off while it is shown). An exact-only bundle's base is the exact mesh.
//
// Events: 'bounds' {box}, 'index', 'base' (first render), 'geometry' (each new surface),
// 'change' (the surface moved: render again), 'progress' (bytes), 'streamerror' {stream,
// patches, message}, 'exact' (the exact mesh is shown), 'exacterror' {message} (a damaged
// or missing tail: the streams' surface stays), 'error' {error, fatal}, 'complete' (the
// first time it is idle: nothing more to fetch for the current view, and all of it shown,
// the exact mesh too if it is wanted; `idle` says so later).
// The main thread copies each surface into the buffers and moves one uniform: no loop
// over vertices runs here.
import { BufferAttribute, BufferGeometry, Color, Frustum, Matrix4, Mesh, Sphere, Box3, Vector2, Vector3 } from 'three';
import { MorphMaterial } from './morph-material.js';
import { streamsOf, plan, culled, remeshErrorAt, projectedError } from './scheduler.js';
import { choiceOf } from './settings.js';
import { RangeFetcher } from './range-fetcher.js';
import { DecoderChannel } from './decoder-channel.js';
import { StreamAssembler } from './stream-assembler.js';

export class PatchwaveModel extends Mesh {
  constructor(loader, url) {
    super(new BufferGeometry(), new MorphMaterial());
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
    this.exactSent = false;       // they went to the worker, and no 'progressive' since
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
      fullDetailMs: 0, started: 0, inFlight: 0, rangeMode: 'unknown', handlerMs: {}, exact: false,
    };
    this.fetcher = new RangeFetcher(url, this.settings, {
      stats: this.stats,
      onBytes: (offset, bytes) => this.timed('bytes', () => this.deliver(offset, bytes)),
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
    this.surface = null;        // the last geometry message shown
    this.patchDepths = null;    // its depth of each patch
    this.pendingKey = null;     // the patches waiting for data, as last told to the worker
    this.hidden = new Set();    // patches the worker's visibility pass saw no pixel of
    this.visibilityTimer = 0;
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
    if (this.exactMode === 'never') {
      // Back to the streams' surface: the worker sends it again, at the depths it had.
      this.exactRequested = false;
      this.fetcher.abort('exact', false);
      if (this.exactSent) this.channel.progressive();
      this.exactSent = false;
    }
    this.pump();
    return this;
  }
  // The bundle ends with an exact tail.
  get hasExactTail() { return this.index?.exact?.kind === 'tail'; }
  // The surface on screen is the exact tail's mesh.
  get exactShown() { return !!this.surface?.exact; }
  // ... or the exact mesh anyway: an exact-only bundle's base. It has no patches.
  get onExactMesh() { return this.exactShown || this.index?.exact?.kind === 'base'; }

  // The patches to refine first (a patch number, an array of them, or null for none).
  // Off while the exact mesh is shown (it has no patches).
  setROI(patches) {
    if (this.onExactMesh) return this;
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
  // Ids of the streams the last view culls (outside the frustum, facing away, or hidden).
  culledStreams() { return this.view ? culled(this.streams, { ...this.view, hidden: this.hiddenPatches }) : []; }
  // Of those, the ones the view alone culls (outside the frustum or facing away), known
  // before any surface: hidden patches are found only on a surface drawn.
  culledByView() { return this.view ? culled(this.streams, { ...this.view, hidden: null }) : []; }
  // The patches hidden behind others, as the scheduler takes them: none at threshold 0
  // (everything in view is fetched, seen or not).
  get hiddenPatches() { return this.pixelThreshold > 0 ? this.hidden : null; }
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
    const ids = this.geometry.getAttribute('patchId');
    if (!hit || !hit.face || !ids || this.onExactMesh) return -1;
    return ids.getX(hit.face.a);
  }

  // ---- streaming -------------------------------------------------------------------
  start() {
    this.stats.started = performance.now();
    mark('patchwave:start');
    this.channel = new DecoderChannel(this.loader.acquireWorker(), this.bundleId, {
      opened: (m) => this.timed('opened', () => this.onOpened(m)),
      based: (m) => { this.stats.baseMs = m.ms; this.counts = m.counts; },
      geometry: (m) => this.timed('geometry', () => this.applyGeometry(m)),
      streamError: (m) => this.timed('streamError', () => this.onStreamError(m)),
      exactError: (m) => this.timed('exactError', () => this.failExact(m.message)),
      visible: (m) => this.timed('visible', () => this.onVisible(m)),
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
      // Without Range that one response was the whole file, read to its end: the model may
      // be idle now, or want the exact tail it brought (no surface may follow to say so).
      if (this.fetcher.wholeFile) this.pump();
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
      else this.pump();  // the whole file came: the tail is there, shown if wanted
    }
  }

  // The index is open: the streams are known, the bytes kept meanwhile are handed on, and
  // the rest of the base is fetched (unless the first response had it, or the whole file comes).
  onOpened({ index, baseRange }) {
    this.index = index;
    this.streams = streamsOf(index);
    this.stats.levels = index.levels;
    this.stats.fileSize = index.fileSize;
    this.stats.exact = this.onExactMesh;
    if (!this.boundsSent) this.sendBounds(index.box);
    this.updateColors();  // a palette entry a patch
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
  // Whether the exact mesh is wanted now: always, or (auto) once every stream the view
  // wants is in, at the finest depth, and the view still needs more than the streams'
  // surface holds.
  exactWanted() {
    if (!this.hasExactTail || this.exactMode === 'never' || this.exactFailed) return false;
    if (this.exactMode === 'always') return true;
    return this.maxDepth >= this.index.levels && this.streamsIn() && this.residualErrorPx() > this.pixelThreshold;
  }

  // A bound, in pixels, on how far the streams' surface lies from the input where the view
  // sees it: the remesh's Hausdorff distance (the index's), at the model's nearest point,
  // plus the most a visible stream still lacks of the remesh (the bound the scheduler
  // refines by, and what a cut stream's cut left out; at that stream's box). Streams set
  // aside (subdivision only) are drawn so on purpose.
  residualErrorPx() {
    if (!this.view) return Infinity;
    const culledNow = new Set(this.culledStreams());
    let lacking = 0;
    for (const s of this.streams) {
      if (culledNow.has(s.id) || this.suppressed.has(s.id)) continue;
      lacking = Math.max(lacking, projectedError(remeshErrorAt(s, this.assembler.received[s.stream]), s.box, this.view));
    }
    return projectedError(this.index.remeshHausdorff ?? 0, this.index.box, this.view) + lacking;
  }

  // Fetches the exact tail when it is wanted (once, after the base); it goes to the
  // worker once whole. The request is not the view's to cancel.
  maybeFetchExact() {
    if (this.exactRequested || !this.assembler.baseDone || !this.stats.firstRenderMs || !this.exactWanted()) return;
    this.exactRequested = true;
    if (this.exactChunk) return this.sendExact();
    if (this.fetcher.wholeFile) return;  // it comes with the one response (deliver sends it)
    const { offset, length } = this.index.exact;
    this.fetcher.fetch(offset + this.assembler.exactHave, offset + length, { key: 'exact', retry: true }).then(() => {
      if (this.exactRequested && !this.exactChunk) this.failExact(`network: ${this.assembler.exactHave} of its ${length} bytes came`);
    }, (error) => {
      if (error.name !== 'AbortError') this.failExact(`network: ${error.message}`);
    });
  }

  sendExact() {
    this.exactSent = true;
    this.channel.exact(this.exactChunk.slice());
  }

  // A damaged exact tail costs only the tail: the streams' surface stays (the worker
  // sends it again, holding every change).
  failExact(message) {
    this.exactFailed = true;
    this.exactRequested = false;
    this.exactSent = false;
    this.errors.push({ stream: 'exact', patches: [], message });
    this.dispatchEvent({ type: 'exacterror', message });
    this.pump();
  }

  // The model's own main-thread work is timed: stats.longestScriptMs (its longest
  // handler) and stats.handlerMs (the longest of each kind).
  timed(kind, f) {
    if (this.disposed) return undefined;
    const t = performance.now();
    try {
      return f();
    } finally {
      const ms = performance.now() - t;
      if (ms > this.stats.longestScriptMs) this.stats.longestScriptMs = ms;
      if (!(ms <= this.stats.handlerMs[kind])) this.stats.handlerMs[kind] = ms;
    }
  }

  // ---- the surface -----------------------------------------------------------------
  // The buffers are the arrays the worker sends (transferred, at the size it chose:
  // `capacity` vertices and faces, the finest level shown and some): each surface's
  // arrays replace the last one's in the same buffer attributes, only the part in use is
  // uploaded, and the draw range selects its faces. No copy and no loop here; a surface
  // of another capacity gets a new geometry.
  setBuffers(m) {
    const c = m.capacity;
    const same = this.capacity && this.capacity.vertices === c.vertices && this.capacity.faces === c.faces;
    const arrays = { position: [m.positions, 3], normal: [m.normals, 3], position0: [m.positions0, 3], normal0: [m.normals0, 3], patchId: [m.patchIds, 1] };
    if (same) {
      const g = this.geometry;
      g.index.array = m.indices;
      markRange(g.index, 3 * m.faceCount);
      for (const [name, [array, size]] of Object.entries(arrays)) {
        g.attributes[name].array = array;
        markRange(g.attributes[name], size * m.vertexCount);
      }
      return;
    }
    const old = this.geometry;
    const g = new BufferGeometry();
    g.setIndex(new BufferAttribute(m.indices, 1));
    for (const [name, [array, size]] of Object.entries(arrays)) g.setAttribute(name, new BufferAttribute(array, size));
    g.boundingBox = old.boundingBox;
    g.boundingSphere = old.boundingSphere;
    this.geometry = g;
    // The old buffers go in a task of their own: deleting them waits on the GL.
    setTimeout(() => old.dispose());
    this.capacity = { ...c };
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

  // A surface from the worker: copied into the buffers, then morphed on the GPU from its
  // start positions to its end positions; the worker hears of it once the morph is over.
  // The exact mesh is shown at once (no morph: another connectivity).
  applyGeometry(m) {
    if (m.exact && !this.exactSent) {
      this.channel.ack();  // set aside meanwhile (exact 'never'): the streams' surface follows
      return;
    }
    const wasExact = this.onExactMesh;
    this.setBuffers(m);
    const g = this.geometry;
    g.setDrawRange(0, 3 * m.faceCount);
    this.shownVertices = m.vertexCount;
    this.surface = m;
    this.noteSurface(m);
    if (wasExact !== this.onExactMesh) this.updateColors();
    if (!this.boundsSent) this.sendBounds(this.index ? this.index.box : m.box);
    if (m.exact) {
      this.morph = null;
      this.material.morph.value = 1;
      this.channel.ack();
      this.dispatchEvent({ type: 'exact' });
      this.dispatchEvent({ type: 'change' });
    } else {
      this.morph = { began: 0, preview: !!m.preview };
      this.material.morph.value = 0;
      this.animate();
    }
    this.pump();
    this.scheduleVisibility();
  }

  // Stats and events of a surface shown; the first one is the first render.
  noteSurface(m) {
    Object.assign(this.stats, {
      depth: m.depth, faces: m.faceCount, vertices: m.vertexCount, decodeMs: m.decodeMs,
      decodeMsTotal: this.stats.decodeMsTotal + m.decodeMs,
    });
    this.patchDepths = m.depths ?? null;
    this.stats.exact = this.onExactMesh;
    this.stats.bitsPerVertex = this.index?.inputVertices ? (8 * this.stats.bytesLoaded) / this.index.inputVertices : 0;
    if (!this.stats.firstRenderMs) {
      this.stats.firstRenderMs = performance.now() - this.stats.started;
      this.stats.firstRenderBytes = this.stats.bytesLoaded;
      this.stats.workerReadyMs = this.channel.readyMs;  // worker start: modules loaded
      mark('patchwave:first-render');
      this.dispatchEvent({ type: 'base' });
    }
    this.history.push({ ms: performance.now() - this.stats.started, bytes: this.stats.bytesLoaded, faces: m.faceCount, depth: m.depth });
    this.dispatchEvent({ type: 'geometry' });
  }

  // One colour a patch, in the material's palette (damaged patches red, the selected
  // ones lighter): a value a patch, whatever the vertex count. The exact mesh has no
  // patches: one colour.
  updateColors() {
    const patches = this.index?.patches.length ?? 1;
    const bad = new Set(this.errors.flatMap((e) => e.patches));
    const c = new Color();
    this.material.setPatchColors(patches, (p) => {
      if (this.onExactMesh) c.setRGB(0.85, 0.85, 0.85);
      else if (bad.has(p)) c.setRGB(0.9, 0.25, 0.2);
      else if (this.patchColors) c.setHSL(((p * 0.618034) % 1), 0.55, this.roi.has(p) ? 0.7 : 0.55);
      else if (this.roi.has(p)) c.setRGB(1, 0.93, 0.75);
      else c.setRGB(0.85, 0.85, 0.85);
      return [c.r, c.g, c.b];
    });
    this.dispatchEvent({ type: 'change' });
  }

  // Geomorph and scheduling run on their own animation frames, between renders.
  animate() {
    if (this.frame || this.disposed || typeof requestAnimationFrame === 'undefined') return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      this.timed('morph', () => this.step());
    });
  }

  // One frame of the morph: the uniform moves (smoothstep over morphMs); at its end the
  // worker may send the next surface.
  step() {
    const m = this.morph;
    if (!m) return;
    const now = performance.now();
    m.began ||= now;
    const t = this.morphMs > 0 ? Math.min(1, (now - m.began) / this.morphMs) : 1;
    this.material.morph.value = t * t * (3 - 2 * t);
    this.dispatchEvent({ type: 'change' });
    if (t < 1) {
      this.animate();
      return;
    }
    this.morph = null;
    if (!m.preview) this.channel.ack();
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
      eye: _eye.toArray(), focalPx, matrix: _matrix.elements.slice(), size: [size.x, size.y], key,
      planes: _frustum.planes.map((p) => [p.normal.x, p.normal.y, p.normal.z, p.constant]),
    };
    this.abortUnwanted(false);
    this.pump();
    this.scheduleVisibility();
  }

  // Which patches the view hides, measured by the worker on the surface it sent last,
  // once the view and the surface have held still for a moment; hidden patches are not
  // refined. The view's clip matrix and a buffer of a third of the canvas go.
  scheduleVisibility() {
    if (this.disposed || !this.stats.firstRenderMs || !this.view || this.exactShown) return;
    clearTimeout(this.visibilityTimer);
    this.visibilityTimer = setTimeout(() => {
      const { matrix, size, key } = this.view;
      this.channel.visibility(matrix, Math.max(1, Math.ceil(size[0] / 3)), Math.max(1, Math.ceil(size[1] / 3)), key);
    }, VISIBILITY_DELAY_MS);
  }

  // The worker's answer, if the view is still the one it was asked about.
  onVisible({ hidden, key }) {
    if (key !== this.viewKey) return;
    const next = new Set(hidden);
    if (next.size === this.hidden.size && hidden.every((p) => this.hidden.has(p))) return;
    this.hidden = next;
    this.abortUnwanted(false);
    this.pump();
  }

  ranked() {
    if (!this.view) return [];
    const { minRequest, maxRequest } = this.settings;
    return plan(this.streams, this.planState(), {
      ...this.view, roi: this.roi, suppressed: this.suppressed, hidden: this.hiddenPatches, pixelThreshold: this.pixelThreshold,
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
      const s = this.streams.find((x) => x.id === id);
      if (!s) continue;  // the exact tail's: wanted whatever the view
      const outsideRoi = roiChanged && this.roi.size && !s.patches.some((p) => this.roi.has(p));
      if (!top.has(id) || outsideRoi) this.fetcher.abort(id);
    }
  }

  // Starts requests while fewer than maxInFlight are open, and tells the worker which
  // patches still wait for data; the exact tail's when it is wanted.
  pump() {
    if (this.disposed || !this.index) return;
    const ranked = this.fetcher.wholeFile ? [] : this.ranked();
    this.sendPending(ranked);
    this.maybeFetchExact();
    // Depth 0: the base alone is shown; or the exact mesh is, or will be ('always'):
    // details would not be used.
    const exactInstead = this.exactShown || (this.exactRequested && this.exactMode === 'always');
    if (this.fetcher.wholeFile || !this.assembler.baseDone || !this.stats.firstRenderMs || !this.view || this.maxDepth <= 0 || exactInstead) {
      this.checkComplete();
      return;
    }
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

  // The patches that wait for data (a stream of theirs wanted or on its way) are drawn
  // as deep as their data reaches; the others at the finest depth: what they have is
  // what this view needs. Told to the worker when the set changes; not before the first
  // view and the first surface (until then every patch waits: the first surface is the
  // base's faces).
  sendPending(ranked) {
    if (!this.stats.firstRenderMs || (!this.view && !this.fetcher.wholeFile)) return;
    const pending = new Set();
    const add = (s) => { for (const p of s.patches) pending.add(p); };
    if (this.fetcher.wholeFile) {
      for (const s of this.streams) if (this.assembler.received[s.stream] < s.length && !this.assembler.failed[s.stream]) add(s);
    } else {
      for (const w of ranked) add(w.stream);
      for (const id of this.fetcher.inflight.keys()) if (id !== 'exact') add(this.streams.find((s) => s.id === id));
    }
    if (this.maxDepth <= 0) pending.clear();
    const key = [...pending].sort((a, b) => a - b).join();
    if (key === this.pendingKey) return;
    this.pendingKey = key;
    this.channel.pending([...pending]);
  }

  // Idle: what the current view wants has arrived, the worker's last surface holds all
  // of it, and its morph is over; or the exact mesh is shown and still wanted (no other
  // surface follows it) and nothing is on its way.
  get idle() {
    if (this.disposed || !this.stats.firstRenderMs || this.morph) return false;
    if (this.exactShown) return this.exactSent && !this.fetcher.inflight.size && !this.stats.inFlight;
    if (this.exactRequested || !this.channel?.upToDate(this.surface)) return false;
    return this.streamsIn() && !this.exactWanted();
  }

  // Every stream the view wants has arrived (without Range: the whole file), nothing is
  // in flight; at depth 0, nothing more is wanted.
  streamsIn() {
    if (this.fetcher.wholeFile) return this.stats.bytesLoaded >= this.stats.fileSize && !this.stats.inFlight;
    if (this.maxDepth <= 0) return true;
    return !!this.view && !this.fetcher.inflight.size && !this.stats.inFlight && this.ranked().length === 0;
  }

  // The first time the model is idle: 'complete' (stats.fullDetailMs, fullDetailBytes).
  checkComplete() {
    if (this.stats.fullDetailMs || !this.idle) return;
    this.stats.fullDetailMs = performance.now() - this.stats.started;
    this.stats.fullDetailBytes = this.stats.bytesLoaded;
    mark('patchwave:idle');
    this.dispatchEvent({ type: 'complete' });
  }

  dispose() {
    this.disposed = true;
    clearTimeout(this.visibilityTimer);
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

// Upload only the part of a buffer in use.
function markRange(attribute, count) {
  attribute.clearUpdateRanges();
  attribute.addUpdateRange(0, count);
  attribute.needsUpdate = true;
}

// A point on the page's performance timeline (the browser's profiler shows it).
function mark(name) {
  if (typeof performance.mark === 'function') performance.mark(name);
}

// The view and the surface hold still this long before the visibility pass runs.
const VISIBILITY_DELAY_MS = 120;

const _size = new Vector2();
const _matrix = new Matrix4();
const _inverse = new Matrix4();
const _frustum = new Frustum();
const _eye = new Vector3();
