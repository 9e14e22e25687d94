// The patchwave package: the loader and its model, the <patchwave-viewer> element
// (defined on import), the scheduler and the settings. `patchwave/loader` and
// `patchwave/viewer` are the same pieces one at a time; `patchwave/wasm` the decoder.
export { PatchwaveLoader, PatchwaveModel, DEFAULT_SETTINGS } from './patchwave-loader.js';
export { PatchwaveViewerElement } from './patchwave-viewer.js';
export { streamsOf, plan, culled, errorAt, remeshErrorAt, projectedError, nextEnd, boxInFrustum, facesAway } from './scheduler.js';
export { withSettings } from './settings.js';
