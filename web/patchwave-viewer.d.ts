import { PerspectiveCamera, Scene, Vector3, WebGLRenderer } from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PatchwaveLoader, PatchwaveModel } from './patchwave-loader.js';

/**
 * <patchwave-viewer>: attributes src, alt, poster, loading (auto | lazy | eager), reveal
 * (auto | interaction), camera-controls, camera-orbit, camera-target, field-of-view,
 * min-camera-orbit, max-camera-orbit, up (y | z), auto-rotate, rotation-per-second,
 * background, wasm-path, decoder-path, worker-limit, max-in-flight, index-guess,
 * pixel-threshold, max-depth, exact (auto | always | never). Events: load, complete, roi,
 * patcherror, exact (the exact mesh is shown), error, poster-dismissed.
 */
export class PatchwaveViewerElement extends HTMLElement {
  readonly model: PatchwaveModel | null;
  readonly loader: PatchwaveLoader;
  readonly renderer: WebGLRenderer;
  readonly scene: Scene;
  readonly camera: PerspectiveCamera;
  readonly controls: OrbitControls;
  /** A screenshot of the canvas. */
  toBlob(options?: { mimeType?: string; qualityArgument?: number }): Promise<Blob>;
  dismissPoster(): void;
  toggleFullscreen(): Promise<void> | void;
  getCameraOrbit(): { theta: number; phi: number; radius: number };
  getCameraTarget(): Vector3;
  getFieldOfView(): number;
}

declare global {
  interface HTMLElementTagNameMap {
    'patchwave-viewer': PatchwaveViewerElement;
  }
}
