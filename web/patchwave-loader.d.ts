import { Loader, LoadingManager, Mesh, BufferGeometry } from 'three';
import { Settings, ExactMode } from './settings.js';
import { StreamInfo } from './scheduler.js';

export { DEFAULT_SETTINGS } from './settings.js';

export interface ModelStats {
  bytesLoaded: number;
  fileSize: number;
  requests: number;
  inFlight: number;
  /** The deepest depth shown, of `levels`. */
  depth: number;
  levels: number;
  faces: number;
  vertices: number;
  decodeMs: number;
  decodeMsTotal: number;
  /** The model's longest main-thread handler, ms. */
  longestScriptMs: number;
  bitsPerVertex: number;
  firstRenderMs: number;
  firstRenderBytes: number;
  /** When the model was first idle (0 until then), and its bytes then. */
  fullDetailMs: number;
  fullDetailBytes?: number;
  rangeMode: string;
  /** The exact mesh is shown (the exact tail's, or an exact-only bundle's base). */
  exact: boolean;
  /** The longest handler of each kind, ms. */
  handlerMs: Record<string, number>;
}

/** A Mesh that streams and refines itself (made by PatchwaveLoader.load). */
export class PatchwaveModel extends Mesh<BufferGeometry> {
  readonly url: string;
  readonly stats: ModelStats;
  readonly streams: StreamInfo[];
  /** The index as the module reads it (null until it is open). */
  readonly index: object | null;
  /** Per surface shown: bytes received then, faces drawn, deepest depth. */
  readonly history: { ms: number; bytes: number; faces: number; depth: number }[];
  readonly errors: { stream: string; patches: number[]; message: string }[];
  /** What the view wants has arrived and is shown (its morph over). */
  readonly idle: boolean;
  /** The depth each patch is drawn at, in the surface shown. */
  readonly patchDepths: number[] | null;
  roi: Set<number>;
  setROI(patches: number | number[] | null): this;
  setSmoothSubdivisionOnly(on: boolean): this;
  setSubdivisionOnly(streamIds: string[]): this;
  setPatchColors(on: boolean): this;
  setMaxDepth(depth: number): this;
  /** The exact tail: 'always' (true), 'never' (false) or 'auto'; at any time. */
  setExact(mode: ExactMode | boolean): this;
  readonly exactMode: ExactMode;
  /** The bundle ends with an exact tail. */
  readonly hasExactTail: boolean;
  /** The surface on screen is the exact tail's mesh (no patches: no colours, no region of interest). */
  readonly exactShown: boolean;
  /** The exact tail was damaged or would not come: the streams' surface stays. */
  readonly exactFailed: boolean;
  culledStreams(): string[];
  /** The streams the view alone culls: outside the frustum or facing away (not the hidden ones). */
  culledByView(): string[];
  received(id: string): number;
  patchAt(hit: { face?: { a: number } | null } | undefined): number;
  dispose(): void;
}

export class PatchwaveLoader extends Loader<PatchwaveModel> {
  constructor(manager?: LoadingManager);
  settings: Settings;
  /** The folder with the decoder module's index.mjs and dist/ (default: ../wasm/ beside this file). */
  setWasmPath(path: string): this;
  /** three.js's examples/jsm/libs/draco/ (default: beside the import map's three). */
  setDecoderPath(path: string): this;
  setSettings(changes: Partial<Settings>): this;
  setWorkerLimit(n: number): this;
  setIndexGuess(bytes: number): this;
  setMaxInFlight(n: number): this;
  load(url: string, onLoad?: (model: PatchwaveModel) => void, onProgress?: (event: { loaded: number; total: number }) => void,
    onError?: (error: Error) => void): PatchwaveModel;
  loadAsync(url: string, onProgress?: (event: { loaded: number; total: number }) => void): Promise<PatchwaveModel>;
  dispose(): this;
}
