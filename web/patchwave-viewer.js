// <patchwave-viewer src="model.pwb" alt="A horse" camera-controls></patchwave-viewer>: a
// Patchwave bundle in one tag, embedded as <model-viewer> embeds a glTF (web/README.md
// has the table of attributes against <model-viewer>'s names).
//   src, alt (the canvas's ARIA label), poster (an image shown until the model is),
//   loading ("auto" | "lazy": fetch nothing until the element nears the viewport;
//   "eager": at once), reveal ("auto": show the model at its first render;
//   "interaction": keep the poster until the user interacts), camera-controls (orbit
//   with one finger or the mouse, pinch and pan with two, wheel, keyboard), camera-orbit,
//   camera-target, field-of-view, min-camera-orbit, max-camera-orbit (camera-framing.js),
//   up ("y" or "z"), auto-rotate, rotation-per-second, background;
//   the streaming settings wasm-path, decoder-path (Draco's decoder), worker-limit,
//   max-in-flight, index-guess, pixel-threshold, max-depth, exact ("auto" | "always" |
//   "never": the bundle's exact tail, the input through Draco; auto when the view needs
//   more than the remesh holds; it may change at any time).
// Click a patch to refine it first (click the background to clear); toggles for patch
// colours, wireframe, "smooth patches: subdivision only" and, for a bundle with an exact
// tail, "exact mesh"; a HUD, a progress bar and error messages; a fullscreen button.
// Methods: toBlob(), dismissPoster(), getCameraOrbit(), getCameraTarget(),
// getFieldOfView(). Events: load (first render), complete, roi, patcherror, exact (the
// exact mesh is shown), error, poster-dismissed.
// Properties: model (the PatchwaveModel), loader, renderer, camera, controls.
import {
  AmbientLight, Color, DirectionalLight, PerspectiveCamera, Raycaster, Scene, Spherical, Vector2, Vector3, WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PatchwaveLoader, DEFAULT_SETTINGS } from './patchwave-loader.js';
import { takesValue } from './settings.js';
import {
  boundingSphere, defaultOrbit, framingDistance, orbitLimits, orbitOffset, parseFov, parseOrbit, parseTarget, radiusLimits,
  radiusOf, upFrame,
} from './camera-framing.js';

// Attributes that are the loader's settings (settings.js): kept for later models once set.
const LOADER_ATTRIBUTES = {
  'worker-limit': 'workerLimit', 'max-in-flight': 'maxInFlight', 'index-guess': 'indexGuess', 'min-request': 'minRequest',
};
// Attributes of one model: their default when the attribute is gone.
const MODEL_ATTRIBUTES = { 'pixel-threshold': 'pixelThreshold', 'max-depth': 'maxDepth', exact: 'exact' };
const CAMERA_ATTRIBUTES = ['camera-orbit', 'camera-target', 'field-of-view', 'min-camera-orbit', 'max-camera-orbit'];
// Setting `name` as attribute `attribute` holds it (null: absent), or its default, with a
// console warning, when the attribute holds a value the setting does not take: a typo in
// a page leaves the viewer working (it threw, from the attribute callback or on opening).
function attributeSetting(attribute, name, value) {
  const fallback = DEFAULT_SETTINGS[name];
  if (value === null || takesValue(name, value)) return value ?? fallback;
  console.warn(`patchwave-viewer: ${attribute}="${value}" is not a value it takes; using ${fallback}`);
  return fallback;
}

// "Near the viewport": this far outside it, the element starts loading.
const LAZY_MARGIN = '200px';
// Keyboard steps: an orbit step, a zoom factor.
const KEY_ANGLE = Math.PI / 16, KEY_ZOOM = 1.15;

const STYLE = `
:host { display: block; position: relative; width: 100%; height: 480px; overflow: hidden;
  font: 12px/1.35 system-ui, sans-serif; color: #e8e8e8; background: #1d2026; }
canvas { display: block; width: 100%; height: 100%; outline: none; }
canvas:focus-visible { box-shadow: inset 0 0 0 2px #5fb3ff; }
.poster { position: absolute; inset: 0; background: center / contain no-repeat; pointer-events: none;
  transition: opacity .3s; }
.poster.hidden { opacity: 0; }
.hud { position: absolute; left: 8px; top: 8px; padding: 6px 8px; background: rgba(0,0,0,.55);
  border-radius: 4px; white-space: pre; font-family: ui-monospace, monospace; pointer-events: none; }
.bar { position: absolute; left: 0; right: 0; bottom: 0; height: 4px; background: rgba(255,255,255,.12); }
.bar > div { height: 100%; width: 0; background: #5fb3ff; transition: width .15s; }
.tools { position: absolute; right: 8px; top: 8px; display: flex; flex-direction: column; gap: 3px;
  padding: 6px 8px; background: rgba(0,0,0,.55); border-radius: 4px; }
.tools label { cursor: pointer; user-select: none; }
.tools button { font: inherit; color: inherit; background: rgba(255,255,255,.1); border: 0; border-radius: 3px; cursor: pointer; }
.messages { position: absolute; left: 8px; right: 8px; bottom: 10px; display: flex; flex-direction: column; gap: 3px; }
.messages div { padding: 4px 8px; border-radius: 4px; background: rgba(150,30,30,.85); }
.messages div.note { background: rgba(40,40,40,.8); }
`;

export class PatchwaveViewerElement extends HTMLElement {
  static get observedAttributes() {
    return ['src', 'alt', 'poster', 'loading', 'up', 'auto-rotate', 'rotation-per-second', 'camera-controls', 'exact', ...CAMERA_ATTRIBUTES];
  }

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    root.innerHTML = `<style>${STYLE}</style><canvas part="canvas" tabindex="0" role="img"></canvas>
      <div class="poster" part="default-poster"></div>
      <div class="hud" part="hud"></div>
      <div class="tools" part="tools">
        <label><input type="checkbox" name="colors"> patch colours</label>
        <label><input type="checkbox" name="wireframe"> wireframe</label>
        <label><input type="checkbox" name="smooth"> smooth patches: subdivision only</label>
        <label hidden><input type="checkbox" name="exact"> exact mesh</label>
        <button type="button" name="fullscreen" part="fullscreen-button" aria-label="fullscreen">fullscreen</button>
      </div>
      <div class="messages" part="messages" role="status"></div>
      <div class="bar" part="progress"><div></div></div>`;
    this.canvas = root.querySelector('canvas');
    this.poster = root.querySelector('.poster');
    this.hud = root.querySelector('.hud');
    this.bar = root.querySelector('.bar > div');
    this.messages = root.querySelector('.messages');
    this.toggles = Object.fromEntries([...root.querySelectorAll('input')].map((i) => [i.name, i]));
    this.frames = [];
    this.errorLines = new Map();
    this.revealed = false;     // the poster was dismissed (reveal="interaction")
    this.nearViewport = false;
    this.sphere = null;        // the model's bounding sphere, once known
    this.longestHandlerMs = 0; // the element's own longest handler (render calls excluded)
    this.updateLabel();
  }

  connectedCallback() {
    if (this.renderer) return;
    this.setupScene();
    this.setupToggles();
    this.setupPicking();
    this.setupInteraction();
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(this);
    this.resize();
    this.renderer.setAnimationLoop((t) => this.frame(t));
    this.updatePoster();
    // Lazy (the default, as <model-viewer>'s "auto"): nothing is fetched before the
    // element nears the viewport.
    this.lazyObserver = new IntersectionObserver((entries) => {
      if (!entries.some((e) => e.isIntersecting)) return;
      this.nearViewport = true;
      this.lazyObserver.disconnect();
      this.openIfDue();
    }, { rootMargin: LAZY_MARGIN });
    this.lazyObserver.observe(this);
    this.openIfDue();
  }

  disconnectedCallback() {
    this.renderer?.setAnimationLoop(null);
    this.resizeObserver?.disconnect();
    this.lazyObserver?.disconnect();
    this.model?.dispose();
    this.loader?.dispose();
    this.controls?.dispose();
    this.renderer?.dispose();
    this.renderer = null;
    this.model = null;
  }

  attributeChangedCallback(name, old, value) {
    if (name === 'alt') this.updateLabel();
    if (!this.renderer) return;
    if (name === 'src' || name === 'loading') this.openIfDue();
    else if (name === 'poster') this.updatePoster();
    else if (name === 'up') this.setupControls();
    else if (name === 'auto-rotate' || name === 'rotation-per-second' || name === 'camera-controls') this.updateControls();
    else if (CAMERA_ATTRIBUTES.includes(name) && value !== old) this.frameModel();
    else if (name === 'exact' && this.model && value !== old) {
      this.model.setExact(attributeSetting('exact', 'exact', value));
      this.syncExactToggle();
    }
  }

  setupScene() {
    // A software rasteriser (no GPU) gets no multisampling and one pixel per CSS pixel.
    const software = isSoftwareGL();
    this.renderer = new WebGLRenderer({ canvas: this.canvas, antialias: !software, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(software ? 1 : Math.min(2, window.devicePixelRatio || 1));
    this.scene = new Scene();
    this.scene.background = new Color(this.getAttribute('background') || '#1d2026');
    this.camera = new PerspectiveCamera(parseFov(this.getAttribute('field-of-view')) * (180 / Math.PI), 1, 0.01, 100);
    this.scene.add(new AmbientLight('white', 0.55));
    const sun = new DirectionalLight('white', 2.2);
    sun.position.set(1, 2, 3);
    this.camera.add(sun);
    this.scene.add(this.camera);
    this.loader = new PatchwaveLoader();
    this.setupControls();
  }

  // Orbit controls about the model's up axis (made again when `up` changes).
  setupControls() {
    const target = this.controls?.target.clone();
    this.controls?.dispose();
    this.camera.up.set(...upFrame(this.up)([0, 1, 0]));
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = true;
    if (target) this.controls.target.copy(target);
    // Frames are drawn on demand: when the view, the surface or the options change.
    this.controls.addEventListener('change', () => this.invalidate());
    this.controls.addEventListener('start', () => this.dismissPoster());
    this.updateControls();
    if (this.sphere) this.frameModel();
  }

  updateControls() {
    this.controls.enabled = this.hasAttribute('camera-controls');
    this.controls.autoRotate = this.hasAttribute('auto-rotate');
    // <model-viewer>'s rotation-per-second (default 32deg); three's speed 1 is 6deg/s.
    const perSecond = parseOrbit(this.getAttribute('rotation-per-second') ?? '32deg', { theta: (32 * Math.PI) / 180 }).theta;
    this.controls.autoRotateSpeed = (perSecond * (180 / Math.PI)) / 6;
  }

  get up() { return this.getAttribute('up') === 'z' ? 'z' : 'y'; }

  updateLabel() {
    this.shadowRoot.querySelector('canvas').setAttribute('aria-label', this.getAttribute('alt') || 'A 3D model');
  }

  setupToggles() {
    this.toggles.colors.addEventListener('change', () => {
      this.model?.setPatchColors(this.toggles.colors.checked);
      this.invalidate();
    });
    this.toggles.wireframe.addEventListener('change', () => {
      if (this.model) this.model.material.wireframe = this.toggles.wireframe.checked;
      this.invalidate();
    });
    this.toggles.smooth.addEventListener('change', () => this.model?.setSmoothSubdivisionOnly(this.toggles.smooth.checked));
    this.toggles.exact.addEventListener('change', () => this.model?.setExact(this.toggles.exact.checked ? 'always' : 'never'));
    this.shadowRoot.querySelector('button[name=fullscreen]').addEventListener('click', () => this.toggleFullscreen());
  }

  // Keyboard (with camera-controls): arrows orbit, + and - (or PageUp, PageDown) zoom;
  // any input dismisses a poster kept for reveal="interaction".
  setupInteraction() {
    for (const type of ['pointerdown', 'keydown', 'wheel']) this.canvas.addEventListener(type, () => this.dismissPoster(), { passive: true });
    this.canvas.addEventListener('keydown', (e) => {
      if (!this.controls.enabled) return;
      const turn = { ArrowLeft: [-KEY_ANGLE, 0], ArrowRight: [KEY_ANGLE, 0], ArrowUp: [0, -KEY_ANGLE], ArrowDown: [0, KEY_ANGLE] }[e.key];
      const zoom = { '+': 1 / KEY_ZOOM, '=': 1 / KEY_ZOOM, PageUp: 1 / KEY_ZOOM, '-': KEY_ZOOM, PageDown: KEY_ZOOM }[e.key];
      if (!turn && !zoom) return;
      e.preventDefault();
      this.orbitBy(turn?.[0] ?? 0, turn?.[1] ?? 0, zoom ?? 1);
    });
  }

  // Turns the camera about the target (theta, phi in radians) and scales its distance,
  // within the controls' limits.
  orbitBy(dTheta, dPhi, scale) {
    const c = this.controls;
    const offset = new Vector3().subVectors(this.camera.position, c.target);
    const local = this.up === 'z' ? new Vector3(offset.x, offset.z, -offset.y) : offset.clone();
    const s = new Spherical().setFromVector3(local);
    s.theta = Math.min(c.maxAzimuthAngle, Math.max(c.minAzimuthAngle, s.theta + dTheta));
    s.phi = Math.min(c.maxPolarAngle, Math.max(c.minPolarAngle, s.phi + dPhi));
    s.radius = Math.min(c.maxDistance, Math.max(c.minDistance, s.radius * scale));
    this.camera.position.set(...orbitOffset(s.theta, s.phi, s.radius, this.up)).add(c.target);
    c.update();
    this.invalidate();
  }

  // Opens the model when `src` is set and the element may load (eager, or near the viewport).
  openIfDue() {
    const src = this.getAttribute('src');
    if (!src || !this.renderer) return;
    if (this.getAttribute('loading') !== 'eager' && !this.nearViewport) return;
    const url = new URL(src, document.baseURI).href;
    if (this.model?.url === url) return;
    this.open(src);
  }

  open(src) {
    if (this.model) {
      this.scene.remove(this.model);
      this.model.dispose();
    }
    this.errorLines.clear();
    this.renderMessages();
    this.applyLoaderAttributes();
    const url = new URL(src, document.baseURI).href;
    const model = this.loader.load(url, () => {
      this.updatePoster();
      this.dispatchEvent(new CustomEvent('load', { detail: model }));
    });
    this.model = model;
    for (const type of ['change', 'geometry', 'progress', 'streamerror']) model.addEventListener(type, () => this.invalidate());
    // Compile the shader while the first bytes load, not at the first frame that draws it,
    // in a task of its own (three.js builds the programs at once: 40 ms with a software GL).
    setTimeout(() => {
      if (this.model === model) this.renderer?.compileAsync?.(model, this.camera, this.scene).catch(() => {});
    });
    model.setPatchColors(this.toggles.colors.checked);
    model.material.wireframe = this.toggles.wireframe.checked;
    model.addEventListener('bounds', ({ box }) => {
      this.sphere = boundingSphere(box);
      this.frameModel();
    });
    model.addEventListener('index', () => {
      if (this.toggles.smooth.checked) model.setSmoothSubdivisionOnly(true);
      // The exact mesh's toggle, for a bundle with an exact tail: checked while it is shown or asked for.
      const label = this.toggles.exact.parentElement;
      label.hidden = !model.hasExactTail;
      if (model.hasExactTail) label.lastChild.textContent = ` exact mesh (${(model.index.exact.length / 1024).toFixed(1)} KiB)`;
      this.syncExactToggle();
    });
    model.addEventListener('exact', () => {
      this.syncExactToggle();
      this.dispatchEvent(new CustomEvent('exact', { detail: model }));
    });
    model.addEventListener('geometry', () => this.syncExactToggle());
    this.listenForErrors(model);
    model.addEventListener('complete', () => this.dispatchEvent(new CustomEvent('complete', { detail: model })));
    this.scene.add(model);
  }

  // The loader's options as the attributes say when the model is opened.
  applyLoaderAttributes() {
    const wasm = this.getAttribute('wasm-path');
    const decoder = this.getAttribute('decoder-path');
    if (wasm) this.loader.setWasmPath(new URL(wasm, document.baseURI).href);
    if (decoder) this.loader.setDecoderPath(new URL(decoder, document.baseURI).href);
    const changes = {};
    for (const [attribute, name] of Object.entries(LOADER_ATTRIBUTES)) {
      if (this.hasAttribute(attribute)) changes[name] = attributeSetting(attribute, name, this.getAttribute(attribute));
    }
    for (const [attribute, name] of Object.entries(MODEL_ATTRIBUTES)) {
      changes[name] = attributeSetting(attribute, name, this.getAttribute(attribute));
    }
    this.loader.setSettings(changes);
  }

  // The exact mesh's toggle: checked while the exact mesh is shown, or asked for and coming.
  syncExactToggle() {
    const m = this.model;
    if (m) this.toggles.exact.checked = m.exactShown || (m.exactMode === 'always' && !m.exactFailed);
  }

  listenForErrors(model) {
    model.addEventListener('exacterror', (e) => {
      this.errorLines.set('exact', `exact tail: ${e.message} — the streams' surface stays`);
      this.renderMessages();
      this.syncExactToggle();
    });
    model.addEventListener('streamerror', (e) => {
      const which = e.patches.length ? `patch${e.patches.length > 1 ? 'es' : ''} ${e.patches.join(', ')}` : e.stream;
      this.errorLines.set(e.stream, `${which}: ${e.message} — shown without its details; the rest still refines`);
      this.renderMessages();
      this.dispatchEvent(new CustomEvent('patcherror', { detail: e }));
    });
    model.addEventListener('error', (e) => {
      this.errorLines.set(e.fatal ? 'fatal' : `note${this.errorLines.size}`, e.error.message);
      this.renderMessages();
      this.dispatchEvent(new CustomEvent('error', { detail: e }));
    });
  }

  renderMessages() {
    this.messages.replaceChildren(...[...this.errorLines].map(([key, text]) => {
      const d = document.createElement('div');
      d.textContent = text;
      d.dataset.key = key;
      if (key.startsWith('note')) d.className = 'note';
      return d;
    }));
  }

  // The camera as camera-orbit, camera-target and field-of-view say, the orbit's radius
  // in % of the distance at which the bounding sphere fills the view; the limits
  // (min-/max-camera-orbit) on the controls.
  frameModel() {
    if (!this.sphere) return;
    const { centre, radius } = this.sphere;
    const fov = parseFov(this.getAttribute('field-of-view'));
    const framing = framingDistance(radius, fov, this.camera.aspect);
    const orbit = parseOrbit(this.getAttribute('camera-orbit'), defaultOrbit());
    const target = parseTarget(this.getAttribute('camera-target'), centre);
    const limits = orbitLimits(this.getAttribute('min-camera-orbit'), this.getAttribute('max-camera-orbit'));
    const zoom = radiusLimits(limits, framing);
    const c = this.controls;
    Object.assign(c, {
      minAzimuthAngle: limits.min.theta, maxAzimuthAngle: limits.max.theta, minPolarAngle: limits.min.phi,
      maxPolarAngle: limits.max.phi, minDistance: zoom.min, maxDistance: zoom.max,
    });
    const d = Math.min(zoom.max, Math.max(zoom.min, radiusOf(orbit.radius, framing, framing)));
    const phi = Math.min(limits.max.phi, Math.max(limits.min.phi, orbit.phi));
    this.camera.fov = fov * (180 / Math.PI);
    this.camera.position.set(...orbitOffset(orbit.theta, phi, d, this.up)).add(new Vector3(...target));
    c.target.set(...target);
    this.updateClipping();
    c.update();
    this.invalidate();
  }

  // Near and far planes around the bounding sphere from where the camera is.
  updateClipping() {
    if (!this.sphere) return;
    const d = this.camera.position.distanceTo(new Vector3(...this.sphere.centre));
    const r = this.sphere.radius;
    this.camera.near = Math.max(r * 1e-3, (d - r) * 0.9);
    this.camera.far = (d + r) * 1.1;
    this.camera.updateProjectionMatrix();
  }

  // {theta, phi, radius} of the camera now, as <model-viewer>'s getCameraOrbit().
  getCameraOrbit() {
    const o = new Vector3().subVectors(this.camera.position, this.controls.target);
    const local = this.up === 'z' ? new Vector3(o.x, o.z, -o.y) : o;
    const s = new Spherical().setFromVector3(local);
    return { theta: s.theta, phi: s.phi, radius: s.radius, toString: () => `${s.theta}rad ${s.phi}rad ${s.radius}m` };
  }
  getCameraTarget() { return this.controls.target.clone(); }
  getFieldOfView() { return this.camera.fov; }

  // The poster stays until the model's first render (reveal="auto") or, with
  // reveal="interaction", until the user interacts (or dismissPoster() is called).
  updatePoster() {
    const poster = this.getAttribute('poster');
    this.poster.style.backgroundImage = poster ? `url("${new URL(poster, document.baseURI).href}")` : '';
    const interaction = this.getAttribute('reveal') === 'interaction';
    const shown = !!this.model?.stats.firstRenderMs && (!interaction || this.revealed);
    this.poster.classList.toggle('hidden', shown || !poster);
  }

  dismissPoster() {
    if (this.revealed) return;
    this.revealed = true;
    this.updatePoster();
    this.dispatchEvent(new CustomEvent('poster-dismissed'));
  }

  toggleFullscreen() {
    if (document.fullscreenElement === this) return document.exitFullscreen();
    return this.requestFullscreen?.();
  }

  // A screenshot of the canvas (as <model-viewer>'s toBlob): {mimeType, qualityArgument}.
  toBlob({ mimeType = 'image/png', qualityArgument } = {}) {
    this.renderer.render(this.scene, this.camera);
    return new Promise((resolve, reject) => {
      this.canvas.toBlob((blob) => (blob ? resolve(blob) : reject(new Error('no image'))), mimeType, qualityArgument);
    });
  }

  setupPicking() {
    const raycaster = new Raycaster();
    let down = null;
    this.canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    this.canvas.addEventListener('pointerup', (e) => {
      if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4 || !this.model?.index) return;
      const r = this.canvas.getBoundingClientRect();
      const ndc = new Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
      raycaster.setFromCamera(ndc, this.camera);
      const hit = raycaster.intersectObject(this.model, false)[0];
      const patch = this.model.patchAt(hit);
      this.model.setROI(patch >= 0 ? patch : null);
      this.model.updateColors();
      this.dispatchEvent(new CustomEvent('roi', { detail: { patch } }));
    });
  }

  resize() {
    const w = Math.max(1, this.clientWidth), h = Math.max(1, this.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.invalidate();
  }

  invalidate() { this.dirty = true; }

  // One animation frame: the element's own work is timed (longestHandlerMs), apart from
  // three.js's render call (longestRenderMs: drawing and uploading buffers).
  frame(t) {
    const began = performance.now();
    // Damped orbiting and auto-rotation keep moving after the pointer stops (they fire 'change').
    const dt = this.lastFrame ? (t - this.lastFrame) / 1000 : 0;
    this.lastFrame = t;
    this.controls.update(dt);
    while (this.frames.length && t - this.frames[0] > 1000) this.frames.shift();
    let renderMs = 0;
    if (this.dirty) {
      this.dirty = false;
      this.frames.push(t);
      this.updateClipping();
      const started = performance.now();
      this.renderer.render(this.scene, this.camera);
      // The script side of a frame (the GPU's share is not in it).
      renderMs = performance.now() - started;
      this.longestRenderMs = Math.max(this.longestRenderMs ?? 0, renderMs);
    }
    if (this.model && t - (this.hudAt ?? 0) > 100) {
      this.hudAt = t;
      this.updateHud();
    }
    this.longestHandlerMs = Math.max(this.longestHandlerMs, performance.now() - began - renderMs);
  }

  updateHud() {
    const s = this.model.stats;
    const kb = (b) => (b / 1024).toFixed(1);
    // Frames drawn in the last second (drawing is on demand: 0 while nothing changes).
    const fps = this.frames.length;
    const roi = s.exact ? 'off (exact mesh)' : this.model.roi.size ? [...this.model.roi].join(', ') : 'none';
    const x = this.model.index?.exact;
    const surface = s.exact ? `exact (${x?.positionBits}-bit Draco of the input)` : `streams${x?.kind === 'tail' ? ' (exact tail not shown)' : ''}`;
    this.hud.textContent =
      `bytes      ${kb(s.bytesLoaded)} / ${kb(s.fileSize)} KiB\n` +
      `bits/vert  ${s.bitsPerVertex.toFixed(2)}\n` +
      `triangles  ${grouped(s.faces)}  (depth ${Math.max(0, s.depth)}/${s.levels})\n` +
      `surface    ${surface}\n` +
      `decode     ${s.decodeMs.toFixed(1)} ms (total ${s.decodeMsTotal.toFixed(0)} ms)\n` +
      `fps        ${fps.toFixed(0)}${fps ? '' : ' (idle)'}\n` +
      `requests   ${s.requests} (${s.inFlight} open)  ${s.rangeMode}\n` +
      `roi        ${roi}`;
    this.bar.style.width = `${s.fileSize ? Math.min(100, (100 * s.bytesLoaded) / s.fileSize) : 0}%`;
  }
}

// 242,176: thousands grouped by hand, since the first toLocaleString of a page loads the
// locale data (55 ms in the horse's first frame, measured).
function grouped(n) {
  return String(n).replace(/\B(?=(\d{3})+(?!\d))/g, ',');
}

function isSoftwareGL() {
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    const info = gl?.getExtension('WEBGL_debug_renderer_info');
    const name = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : '';
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|software/i.test(name);
  } catch {
    return false;
  }
}

if (!customElements.get('patchwave-viewer')) customElements.define('patchwave-viewer', PatchwaveViewerElement);
