// Types of the Patchwave WebAssembly decoder (index.mjs).

export type Bytes = Uint8Array | ArrayBuffer | ArrayBufferView;
export type Vec3 = [number, number, number];

export interface Box {
  min: Vec3;
  max: Vec3;
}

export interface ChunkRecord {
  kind: 'base' | 'patch' | 'seam' | 'exact';
  crc32: number;
  /** From the start of the file. */
  offset: number;
  length: number;
}

export interface TruncationRecord {
  /** A prefix of the stream, in bytes. */
  bytes: number;
  /** Estimated RMS surface distance to the coded mesh after that prefix, world units
   *  (stored to 6 significant bits; non-increasing along a table). */
  rmsError: number;
  /** A bound on the displacement still missing: how far a vertex of the stream's region
   *  still moves before the stream is whole (rounded up; 0 at the last point). */
  maxError: number;
}

/** A patch stream or a seam stream. */
export interface StreamRecord {
  /** Stream number: patches 0..P-1, then seams P..P+S-1. */
  stream: number;
  kind: 'patch' | 'seam';
  /** Index of its stream in `chunks`: 1 + stream. */
  chunk: number;
  crc32: number;
  /** Byte range of its stream in the file (the chunk's). */
  offset: number;
  length: number;
  /** 0 smooth, 1 rough, 255 unclassified. */
  cluster: number;
  /** 0 Butterfly, 1 linear. */
  filter: number;
  normalShift: number;
  flags: number;
  /** The stream is the encoder's whole stream (not cut by rate control). */
  complete: boolean;
  /** Quantisation step of level-0 details, world units. */
  step: number;
  /** Holds the surface the stream refines (stored in 255ths of the mesh box, rounded outward). */
  box: Box;
  /** Unit axis and cosine of the half-angle, holding every normal of the stream's surface
   *  (axis stored in octahedral bytes, angle rounded up); cos = -1 when it faces every way. */
  cone: { axis: Vec3; cos: number };
  /** Increasing bytes; the last is the whole stream. */
  truncation: TruncationRecord[];
  /** Seams only: the two patches it joins. */
  patches?: [number, number];
}

/** @deprecated use StreamRecord */
export type PatchRecord = StreamRecord;

/** The encoder's rate-distortion order: fetch `stream` up to its first `bytes` bytes. */
export interface FetchStep {
  stream: number;
  bytes: number;
}

/** The exact mesh (FORMAT.md): the input itself through Draco. */
export interface ExactRecord {
  /** 'tail': a chunk after every stream; 'base': an exact-only bundle, whose base is it. */
  kind: 'tail' | 'base';
  /** Draco's quantisation of its positions. */
  positionBits: number;
  /** Of the mesh Draco decodes. */
  vertices: number;
  faces: number;
  /** RMS surface distance to the input, world units. */
  rms: number;
  /** Tail only: its chunk (the last), byte range and CRC. */
  chunk?: number;
  offset?: number;
  length?: number;
  crc32?: number;
}

/** The exact mesh decoded: the input's own connectivity, no patches. Plain arrays. */
export interface ExactGeometry {
  vertexCount: number;
  faceCount: number;
  positions: Float32Array;
  normals: Float32Array;
  indices: Uint32Array;
}

export interface BundleIndex {
  versionMajor: number;
  versionMinor: number;
  flags: number;
  fileSize: number;
  inputVertices: number;
  inputFaces: number;
  baseVertices: number;
  baseFaces: number;
  levels: number;
  box: Box;
  remeshRms: number;
  remeshHausdorff: number;
  /** The exact mesh, or null. */
  exact: ExactRecord | null;
  chunks: ChunkRecord[];
  patches: StreamRecord[];
  seams: StreamRecord[];
  fetchOrder: FetchStep[];
  /** The patch of each base face. */
  patchOfBaseFace: Uint32Array;
  /** Base edges along sharp creases (the hierarchy's edge numbers, increasing): predicted by the curve rule. */
  creaseEdges: Uint32Array;
  /** Tags of the index's extension sections. */
  extensionTags: number[];
}

/**
 * A decoded surface. The arrays are views on WebAssembly memory, invalidated (length 0)
 * by the next call that may grow it (any Bundle method but the index getters and
 * counters): copy them with `.slice()` to keep them.
 */
export interface Geometry {
  depth: number;
  vertexCount: number;
  faceCount: number;
  /** x, y, z a vertex. */
  positions: Float32Array;
  /** Unit area-weighted vertex normals, x, y, z a vertex. */
  normals: Float32Array;
  /** Three vertex indices a face. */
  indices: Uint32Array;
  /** The patch of each vertex (its first face's base face's patch). */
  patchIds: Uint16Array;
  /** The decoder's positions before rounding to float32. */
  readonly positions64: Float64Array;
}

/** A stream the whole-file flow dropped (CRC mismatch, or a stream the decoder found corrupt). */
export interface DamagedStream {
  stream: number;
  /** The decoder's note, e.g. "patchwave: patch 0 (chunk 1) dropped: patch 0: CRC mismatch". */
  message: string;
  /** @deprecated use stream */
  readonly patch: number;
}

export class Bundle {
  private constructor();
  readonly index: BundleIndex;
  readonly levels: number;
  readonly patchCount: number;
  readonly seamCount: number;
  /** Patches 0..patchCount-1, then seams. */
  readonly streamCount: number;
  /** The index record of a stream. */
  stream(s: number): StreamRecord;
  /** The streams patch `patch` needs: its own, then its seams' (after the base is set). */
  streamsOfPatch(patch: number): number[];
  /** Appends the next bytes of a stream; pieces of any size, decoding resumes. */
  feedStream(stream: number, bytes: Bytes): void;
  /** The whole stream has arrived: checks its length and CRC. */
  finishStream(stream: number): void;
  /** Forgets a damaged stream: synthesised without details until fed anew. */
  dropStream(stream: number): void;
  streamBytesReceived(stream: number): number;
  streamFinished(stream: number): boolean;
  /** Seam k (stream patchCount + k). */
  feedSeam(seam: number, bytes: Bytes): void;
  finishSeam(seam: number): void;
  dropSeam(seam: number): void;
  /** Bytes of each stream that `budget` stream bytes buy in the index's fetch order. */
  fetchGrants(budget: number, allowed?: (stream: number) => boolean): number[];
  /**
   * A depth per patch (0..levels; -1 or missing: `depth`, default the finest), stitched
   * without cracks where neighbours differ. Unfed patches are the subdivision surface.
   */
  geometryPatches(patchDepth?: ArrayLike<number>, depth?: number): Geometry;
  /** Per patch, 1 + the deepest level with a nonzero decoded detail in its streams (0: none yet). */
  patchDetailDepths(): Int32Array;
  /** The two ends of the parent edge of each vertex above the base, in vertex order. */
  vertexParents(): Uint32Array;
  /** Byte range of the base chunk in the file. */
  readonly baseRange: { offset: number; length: number };
  readonly hasBase: boolean;
  /** The base chunk's bytes: checked (length, CRC), Draco-decoded in JavaScript, set. */
  setBase(chunkBytes: Bytes): Promise<void>;
  /** An already decoded base: float32 x, y, z a vertex and 3 indices a face, Draco's order. */
  setBaseMesh(positions: Float32Array, faces: Uint32Array | ArrayLike<number>): void;
  /** @deprecated use feedStream (patch p's stream is stream p) */
  feed(patch: number, bytes: Bytes): void;
  /** @deprecated use finishStream */
  finish(patch: number): void;
  /** @deprecated use dropStream */
  drop(patch: number): void;
  /** @deprecated use streamBytesReceived */
  bytesReceived(patch: number): number;
  /** @deprecated use streamFinished */
  finished(patch: number): boolean;
  /** Set by decodeBundle: the streams that were damaged and dropped. */
  damaged?: DamagedStream[];
  /** Set by decodeBundle: the bytes of the file it used. */
  bytesUsed?: number;
  /** Set by decodeBundle: the exact mesh, when the exact tail was there whole. */
  exactGeometry?: ExactGeometry | null;
  /** Set by decodeBundle: why a damaged exact tail was dropped ("patchwave: exact tail (chunk 4) dropped: ..."). */
  exactError?: string | null;
  /** The exact mesh's record, or null. */
  readonly exact: ExactRecord | null;
  /** Byte range and CRC of the exact tail in the file, or null: what a client fetches last. */
  readonly exactRange: { offset: number; length: number; crc32: number } | null;
  /** The exact tail's bytes: checked (length, CRC), Draco-decoded in JavaScript. */
  decodeExact(chunkBytes: Bytes): Promise<ExactGeometry>;
  /** Counts of a level (0 before the base is set). */
  vertexCount(level: number): number;
  faceCount(level: number): number;
  /** The surface at `depth` (0..levels, default -1: the finest) from what has arrived. */
  geometry(depth?: number): Geometry;
  /** Frees the decoder's memory; the bundle cannot be used afterwards. */
  dispose(): void;
}

export class Hierarchy {
  private constructor();
  readonly levels: number;
  vertexCount(level: number): number;
  faceCount(level: number): number;
  edgeCount(level: number): number;
  /** View on module memory; copy it before the next call. */
  faces(level: number): Uint32Array | null;
  edges(level: number): Uint32Array | null;
  dispose(): void;
}

/** The parts of a Draco decoder module (draco3d, or three.js's copy) this package uses. */
export interface DracoDecoderModule {
  [name: string]: any;
}

export interface Patchwave {
  /** The Emscripten module. */
  readonly module: any;
  /** The Draco decoder in use, loaded on first call. */
  draco(): Promise<DracoDecoderModule>;
  /** Bytes of header + index, from the first bytes of a bundle (its header at least). */
  headerAndIndexSize(first: Bytes): number;
  /** What the first bytes of a bundle tell before its index is whole. */
  bundlePrefix(first: Bytes): BundlePrefix;
  /** CRC-32 of some bytes, as the bundle's checksums are computed. */
  crc32(bytes: Bytes): number;
  /** Where the Draco bitstream lies inside a base chunk's bytes. */
  baseChunkDraco(chunkBytes: Bytes): { offset: number; length: number };
  /** Bytes of each stream that `budget` stream bytes buy in the index's fetch order. */
  fetchGrants(index: BundleIndex, budget: number, allowed?: (stream: number) => boolean): number[];
  /** A bundle from its header and index bytes. */
  openBundle(headerAndIndex: Bytes): Bundle;
  /** A whole file, or its first maxBytes bytes, fed as the native `patchwave decode` does. */
  decodeBundle(file: Bytes, options?: { maxBytes?: number; exact?: boolean }): Promise<Bundle>;
  buildHierarchy(baseVertexCount: number, faces: ArrayLike<number>, levels: number): Hierarchy;
  /** Bytes the module's allocator has handed out. */
  heapInUse(): number;
  /** Size of the module's memory. */
  readonly memoryBytes: number;
}

export interface BundlePrefix {
  /** First bytes that tell more than these did (0 when everything below is known). */
  needed: number;
  /** Bytes of header + index (0 before the header is there). */
  headerAndIndexSize: number;
  fileSize: number;
  /** The base chunk's range and CRC, from the index's first bytes (null while unknown, or
   *  when the file could not hold it): it can be fetched and checked before the index is whole. */
  base: ChunkRecord | null;
}

export interface LoadOptions {
  /** The .wasm bytes (default: dist/patchwave.wasm, read or fetched; beside dist/index.mjs). */
  wasmBinary?: Uint8Array | ArrayBuffer;
  /** A Draco decoder module or a promise of one (default: npm's draco3d, when first needed). */
  draco?: DracoDecoderModule | Promise<DracoDecoderModule>;
}

export function loadPatchwave(options?: LoadOptions): Promise<Patchwave>;

/** @deprecated use Patchwave.fetchGrants or Bundle.fetchGrants (this one needs a module loaded first) */
export function fetchGrants(index: BundleIndex, budget: number, allowed?: (stream: number) => boolean): number[];

/** Positions and faces of a Draco mesh, in Draco's order. Throws on bytes Draco refuses. */
export function decodeDracoMesh(draco: DracoDecoderModule, bytes: Uint8Array, what?: string): {
  positions: Float32Array;
  faces: Uint32Array;
};

/** Unit area-weighted vertex normals of a float mesh ((0, 0, 1) where they vanish). */
export function vertexNormals(positions: Float32Array, faces: Uint32Array): Float32Array;
