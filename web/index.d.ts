export { PatchwaveLoader, PatchwaveModel, ModelStats, DEFAULT_SETTINGS } from './patchwave-loader.js';
export { PatchwaveViewerElement } from './patchwave-viewer.js';
export {
  streamsOf, plan, culled, errorAt, remeshErrorAt, projectedError, nextEnd, boxInFrustum, facesAway, StreamInfo, View, Wanted,
} from './scheduler.js';
export { Settings, ExactMode, withSettings } from './settings.js';
