// <patchwave-viewer src="model.pwb"></patchwave-viewer>: a Patchwave bundle in one tag.
// Orbit controls; click a patch to make it the region of interest (click the background to
// clear it); toggles for patch colours, wireframe and "smooth patches: subdivision only";
// a HUD (bytes loaded / total, bits per vertex, triangles, decode time, fps), a progress
// bar and error messages. Attributes: src, wasm-path, decoder-path (Draco's decoder),
// worker-limit, max-in-flight, index-guess (bytes of the first request), pixel-threshold
// (stop refining a stream once its error projects below this many pixels; default 0.5,
// 0 fetches everything), max-depth (the finest level shown), exact (auto|always|never:
// the bundle's exact tail, the input through Draco; auto when the view needs more than
// the remesh holds), background.
// Properties: model (the PatchwaveModel), loader, renderer, camera, controls.
import {
  AmbientLight, Box3, Color, DirectionalLight, PerspectiveCamera, Raycaster, Scene, Vector2, Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PatchwaveLoader, DEFAULT_SETTINGS } from './patchwave-loader.js';

// Attributes that are the loader's settings (settings.js): kept for later models once set.
const LOADER_ATTRIBUTES = { 'worker-limit': 'workerLimit', 'max-in-flight': 'maxInFlight', 'index-guess': 'indexGuess' };
// Attributes of one model: their default when the attribute is gone.
const MODEL_ATTRIBUTES = { 'pixel-threshold': 'pixelThreshold', 'max-depth': 'maxDepth', exact: 'exact' };

const STYLE = `
:host { display: block; position: relative; width: 100%; height: 480px; overflow: hidden;
  font: 12px/1.35 system-ui, sans-serif; color: #e8e8e8; background: #1d2026; }
canvas { display: block; width: 100%; height: 100%; outline: none; }
.hud { position: absolute; left: 8px; top: 8px; padding: 6px 8px; background: rgba(0,0,0,.55);
  border-radius: 4px; white-space: pre; font-family: ui-monospace, monospace; pointer-events: none; }
.bar { position: absolute; left: 0; right: 0; bottom: 0; height: 4px; background: rgba(255,255,255,.12); }
.bar > div { height: 100%; width: 0; background: #5fb3ff; transition: width .15s; }
.tools { position: absolute; right: 8px; top: 8px; display: flex; flex-direction: column; gap: 3px;
  padding: 6px 8px; background: rgba(0,0,0,.55); border-radius: 4px; }
.tools label { cursor: pointer; user-select: none; }
.messages { position: absolute; left: 8px; right: 8px; bottom: 10px; display: flex; flex-direction: column; gap: 3px; }
.messages div { padding: 4px 8px; border-radius: 4px; background: rgba(150,30,30,.85); }
.messages div.note { background: rgba(40,40,40,.8); }
`;

export class PatchwaveViewerElement extends HTMLElement {
  static get observedAttributes() { return ['src', 'exact']; }

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    root.innerHTML = `<style>${STYLE}</style><canvas part="canvas"></canvas>
      <div class="hud" part="hud"></div>
      <div class="tools" part="tools">
        <label><input type="checkbox" name="colors"> patch colours</label>
        <label><input type="checkbox" name="wireframe"> wireframe</label>
        <label><input type="checkbox" name="smooth"> smooth patches: subdivision only</label>
        <label hidden><input type="checkbox" name="exact"> exact mesh</label>
      </div>
      <div class="messages" part="messages"></div>
      <div class="bar" part="progress"><div></div></div>`;
    this.canvas = root.querySelector('canvas');
    this.hud = root.querySelector('.hud');
    this.bar = root.querySelector('.bar > div');
    this.messages = root.querySelector('.messages');
    this.toggles = Object.fromEntries([...root.querySelectorAll('input')].map((i) => [i.name, i]));
    this.frames = [];
    this.errorLines = new Map();
  }

  connectedCallback() {
    if (this.renderer) return;
    // A software rasteriser (no GPU) gets no multisampling and one pixel per CSS pixel.
    const software = isSoftwareGL();
    this.renderer = new WebGLRenderer({ canvas: this.canvas, antialias: !software, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(software ? 1 : Math.min(2, window.devicePixelRatio || 1));
    this.scene = new Scene();
    this.scene.background = new Color(this.getAttribute('background') || '#1d2026');
    this.camera = new PerspectiveCamera(40, 1, 0.01, 100);
    this.scene.add(new AmbientLight('white', 0.55));
    const sun = new DirectionalLight('white', 2.2);
    sun.position.set(1, 2, 3);
    this.camera.add(sun);
    this.scene.add(this.camera);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = true;
    // Frames are drawn on demand: when the view, the surface or the options change.
    this.controls.addEventListener('change', () => this.invalidate());
    this.loader = new PatchwaveLoader();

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
    this.setupPicking();
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(this);
    this.resize();
    this.renderer.setAnimationLoop((t) => this.frame(t));
    if (this.getAttribute('src')) this.open(this.getAttribute('src'));
  }

  disconnectedCallback() {
    this.renderer?.setAnimationLoop(null);
    this.resizeObserver?.disconnect();
    this.model?.dispose();
    this.loader?.dispose();
    this.controls?.dispose();
    this.renderer?.dispose();
    this.renderer = null;
    this.model = null;
  }

  attributeChangedCallback(name, old, value) {
    if (name === 'src' && this.renderer && value && value !== old) this.open(value);
    if (name === 'exact' && this.model && value !== old) this.model.setExact(value ?? DEFAULT_SETTINGS.exact);
  }

  open(src) {
    if (this.model) {
      this.scene.remove(this.model);
      this.model.dispose();
    }
    this.errorLines.clear();
    this.renderMessages();
    // The loader's options as the attributes say when the model is opened.
    const wasm = this.getAttribute('wasm-path');
    const decoder = this.getAttribute('decoder-path');
    if (wasm) this.loader.setWasmPath(new URL(wasm, document.baseURI).href);
    if (decoder) this.loader.setDecoderPath(new URL(decoder, document.baseURI).href);
    const changes = {};
    for (const [attribute, name] of Object.entries(LOADER_ATTRIBUTES)) {
      if (this.hasAttribute(attribute)) changes[name] = this.getAttribute(attribute);
    }
    for (const [attribute, name] of Object.entries(MODEL_ATTRIBUTES)) {
      changes[name] = this.hasAttribute(attribute) ? this.getAttribute(attribute) : DEFAULT_SETTINGS[name];
    }
    this.loader.setSettings(changes);
    const url = new URL(src, document.baseURI).href;
    const model = this.loader.load(url, () => this.dispatchEvent(new CustomEvent('load', { detail: model })));
    this.model = model;
    for (const type of ['change', 'geometry', 'progress', 'streamerror']) model.addEventListener(type, () => this.invalidate());
    // Compile the shader while the first bytes load, not at the first frame that draws it.
    this.renderer.compileAsync?.(model, this.camera, this.scene).catch(() => {});
    model.setPatchColors(this.toggles.colors.checked);
    model.material.wireframe = this.toggles.wireframe.checked;
    model.addEventListener('bounds', ({ box }) => this.frameModel({ box }));
    model.addEventListener('index', () => {
      if (this.toggles.smooth.checked) model.setSmoothSubdivisionOnly(true);
      // The exact mesh's toggle, for a bundle with an exact tail: checked while it is shown.
      const label = this.toggles.exact.parentElement;
      label.hidden = !model.hasExactTail;
      if (model.hasExactTail) label.lastChild.textContent = ` exact mesh (${(model.index.exact.length / 1024).toFixed(1)} KiB)`;
    });
    model.addEventListener('exact', () => {
      this.toggles.exact.checked = true;
      this.dispatchEvent(new CustomEvent('exact', { detail: model }));
    });
    model.addEventListener('exacterror', (e) => {
      this.errorLines.set('exact', `exact tail: ${e.message} — the streams' surface stays`);
      this.renderMessages();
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
    model.addEventListener('complete', () => this.dispatchEvent(new CustomEvent('complete', { detail: model })));
    this.scene.add(model);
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

  // Camera on the index's box: the whole model in view, from the front.
  frameModel(index) {
    const box = new Box3(new Vector3(...index.box.min), new Vector3(...index.box.max));
    const centre = box.getCenter(new Vector3());
    const radius = box.getSize(new Vector3()).length() / 2;
    const distance = radius / Math.sin((this.camera.fov * Math.PI) / 360);
    this.camera.near = distance / 100;
    this.camera.far = distance * 10;
    this.camera.position.copy(centre).add(new Vector3(0, 0, distance * 1.05));
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.controls.update();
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

  frame(t) {
    // Damped orbiting keeps moving for a while after the pointer stops (it fires 'change').
    this.controls.update();
    while (this.frames.length && t - this.frames[0] > 1000) this.frames.shift();
    if (this.dirty) {
      this.dirty = false;
      this.frames.push(t);
      const started = performance.now();
      this.renderer.render(this.scene, this.camera);
      // The script side of a frame (the GPU's share is not in it).
      this.longestRenderMs = Math.max(this.longestRenderMs ?? 0, performance.now() - started);
    }
    if (this.model && t - (this.hudAt ?? 0) > 100) {
      this.hudAt = t;
      this.updateHud();
    }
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
      `triangles  ${s.faces.toLocaleString('en')}  (depth ${Math.max(0, s.depth)}/${s.levels})\n` +
      `surface    ${surface}\n` +
      `decode     ${s.decodeMs.toFixed(1)} ms (total ${s.decodeMsTotal.toFixed(0)} ms)\n` +
      `fps        ${fps.toFixed(0)}${fps ? '' : ' (idle)'}\n` +
      `requests   ${s.requests} (${s.inFlight} open)  ${s.rangeMode}\n` +
      `roi        ${roi}`;
    this.bar.style.width = `${s.fileSize ? Math.min(100, (100 * s.bytesLoaded) / s.fileSize) : 0}%`;
  }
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
