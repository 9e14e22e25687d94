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
export function nextEnd(stream: StreamInfo, received: number, options?: { minRequest?: number; maxRequest?: number }): number;
export function boxInFrustum(box: StreamInfo['box'], planes: number[][]): boolean;
export function facesAway(box: StreamInfo['box'], cone: StreamInfo['cone'], eye: number[]): boolean;
export function plan(
  streams: StreamInfo[], state: Map<string, { received: number; busy?: boolean; failed?: boolean }>, view: View,
  options?: { minRequest?: number; maxRequest?: number }): Wanted[];
export function culled(streams: StreamInfo[], view: View | null): string[];
