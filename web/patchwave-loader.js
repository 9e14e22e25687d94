// PatchwaveLoader: streams a Patchwave bundle (.pwb) into a three.js Mesh that refines
// itself as bytes arrive. Decoding runs in Web Workers with the WebAssembly module.
//
//   const loader = new PatchwaveLoader()
//     .setWasmPath('/wasm/')                                   // dist/index.mjs + dist/patchwave.wasm
//     .setDecoderPath('/three/examples/jsm/libs/draco/')        // Draco's decoder (base mesh)
//     .setWorkerLimit(2)
//     .setSettings({ pixelThreshold: 1 });                     // settings.js: every tunable
//   const model = await loader.loadAsync('model.pwb');         // resolves at the first render
//   scene.add(model);                                          // refines on its own
//   model.addEventListener('progress', () => console.log(model.stats));
//   ...
//   model.dispose(); loader.dispose();
//
// The pieces, as three.js's DRACOLoader separates them: this file is the Loader (its
// settings, the worker pool, dispose); range-fetcher.js makes the requests;
// decoder-channel.js speaks to a worker (patchwave-worker.js, which holds the module);
// patchwave-model.js is the Mesh, which schedules what to fetch (scheduler.js) and shows
// each surface. The page reads no bundle format: the worker's module does.
import { Loader } from 'three';
import { PatchwaveModel } from './patchwave-model.js';
import { DEFAULT_SETTINGS, withSettings } from './settings.js';
import { workerSource } from './patchwave-worker.js';

export { PatchwaveModel };
export { DEFAULT_SETTINGS };

// Draco's decoder where three.js has it: beside the three.js the page's import map
// names (import.meta.resolve), else ./three/ beside this file. A bundled page, which
// has neither, says where it put the decoder (setDecoderPath).
function defaultDecoderPath() {
  try {
    return new URL('../examples/jsm/libs/draco/', import.meta.resolve('three')).href;
  } catch {
    return new URL('./three/examples/jsm/libs/draco/', import.meta.url).href;
  }
}

export class PatchwaveLoader extends Loader {
  constructor(manager) {
    super(manager);
    // The package's layout (web/ beside wasm/); at a host's root, /wasm/ too.
    this.wasmPath = new URL('../wasm/', import.meta.url).href;
    this.decoderPath = '';
    this.settings = { ...DEFAULT_SETTINGS };
    this.workers = [];
    this.nextBundle = 1;
    this.workerURL = '';  // the worker's script, a Blob URL made once
  }

  setWasmPath(path) { this.wasmPath = path; return this; }
  setDecoderPath(path) { this.decoderPath = path; return this; }
  // Any of settings.js's DEFAULT_SETTINGS, for the models loaded from now on.
  setSettings(changes) { this.settings = withSettings(this.settings, changes); return this; }
  setWorkerLimit(n) { return this.setSettings({ workerLimit: n }); }
  // Bytes asked for by the first request (header + index, and the start of the base).
  setIndexGuess(bytes) { return this.setSettings({ indexGuess: bytes }); }
  setMaxInFlight(n) { return this.setSettings({ maxInFlight: n }); }
  get workerLimit() { return this.settings.workerLimit; }
  get indexGuess() { return this.settings.indexGuess; }
  get maxInFlight() { return this.settings.maxInFlight; }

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

  // A worker for a new bundle: the least busy one, a new one while under the limit. Its
  // answers go to the listener of the bundle number they carry.
  acquireWorker() {
    let pick = this.workers.reduce((a, w) => (!a || w.users < a.users ? w : a), null);
    if (!pick || (pick.users > 0 && this.workers.length < this.settings.workerLimit)) {
      this.workerURL ||= URL.createObjectURL(new Blob([workerSource()], { type: 'text/javascript' }));
      const worker = new Worker(this.workerURL);
      pick = { worker, users: 0, listeners: new Map(), readyMs: 0 };
      const slot = pick;
      const started = performance.now();
      worker.onmessage = (event) => {
        if (event.data.type === 'ready') slot.readyMs = performance.now() - started;
        slot.listeners.get(event.data.bundle)?.(event.data);
      };
      worker.onerror = (event) => {
        for (const l of slot.listeners.values()) l({ type: 'error', message: `worker: ${event.message ?? 'failed to start'}` });
      };
      const decoderPath = this.decoderPath || defaultDecoderPath();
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
    if (this.workerURL) URL.revokeObjectURL(this.workerURL);
    this.workerURL = '';
    return this;
  }
}
