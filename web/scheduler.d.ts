/** A stream as the scheduler sees it: a patch's ('p<k>') or a seam's ('s<k>'). */
export interface StreamInfo {
  id: string;
  stream: number;
  kind: 'patch' | 'seam';
  patches: number[];
  offset: number;
  length: number;
  truncation: { bytes: number; rmsError: number; maxError?: number }[];
  box: { min: number[]; max: number[] };
  cone: { axis: number[]; cos: number };
  cluster: number;
  /** The encoder's whole stream (false: cut by rate control). */
  complete: boolean;
}
export interface View {
  eye: number[];
  /** Frustum planes [nx, ny, nz, d], inside where n.x + d >= 0. */
  planes?: number[][];
  /** Pixels per world unit at distance 1. */
  focalPx: number;
  roi?: Set<number>;
  suppressed?: Set<string>;
  pixelThreshold?: number;
}
export interface Wanted {
  stream: StreamInfo;
  roi: boolean;
  visible: boolean;
  errorPx: number;
  score: number;
  start: number;
  end: number;
  busy: boolean;
}
export function streamsOf(index: object): StreamInfo[];
export function errorAt(stream: StreamInfo, bytes: number): number;
/** What a stream lacks of the remesh's surface after `bytes` (errorAt, and a cut stream's cut once whole). */
export function remeshErrorAt(stream: StreamInfo, bytes: number): number;
/** A distance in pixels where the view sees it largest in the box (at its bounding sphere's nearest point). */
export function projectedError(error: number, box: StreamInfo['box'], view: Pick<View, 'eye' | 'focalPx'>): number;
export function nextEnd(stream: StreamInfo, received: number, options?: { minRequest?: number; maxRequest?: number }): number;
export function boxInFrustum(box: StreamInfo['box'], planes: number[][]): boolean;
export function facesAway(box: StreamInfo['box'], cone: StreamInfo['cone'], eye: number[]): boolean;
export function plan(
  streams: StreamInfo[], state: Map<string, { received: number; busy?: boolean; failed?: boolean }>, view: View,
  options?: { minRequest?: number; maxRequest?: number }): Wanted[];
export function culled(streams: StreamInfo[], view: View | null): string[];
