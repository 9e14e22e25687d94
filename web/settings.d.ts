/** The viewer's tunables (settings.js), every one with its default. */
export interface Settings {
  /** Bytes of the first request (header, index, the start of the base). */
  indexGuess: number;
  /** Range requests open at once. */
  maxInFlight: number;
  /** Times a failed stream request is made again, and the delay before the k-th (x 2^k). */
  retries: number;
  retryDelayMs: number;
  /** A stream request ends at a truncation point at least minRequest, at most maxRequest bytes ahead. */
  minRequest: number;
  maxRequest: number;
  /** Stop refining a stream once the displacement it still lacks projects below this many pixels (0: everything). */
  pixelThreshold: number;
  /** Geomorph duration between two surfaces (0: none). */
  morphMs: number;
  /** The finest depth shown (0: the base mesh only). */
  maxDepth: number;
  /** Decoding workers; each serves several models. */
  workerLimit: number;
  /**
   * The exact tail (the input through Draco, when the bundle has one): 'auto' fetches it once
   * every wanted stream is in and the view still needs more than the streams' surface holds;
   * 'always' right after the base; 'never' keeps the streams' surface.
   */
  exact: ExactMode;
}
export type ExactMode = 'auto' | 'always' | 'never';
export const DEFAULT_SETTINGS: Readonly<Settings>;
/** `changes` may give `exact` as true ('always') or false ('never'). */
export function withSettings(settings: Settings, changes: Partial<Omit<Settings, 'exact'>> & { exact?: ExactMode | boolean }): Settings;
/** `value` as one of the words of setting `name` (true and false: 'always' and 'never'); throws otherwise. */
export function choiceOf(name: 'exact', value: unknown): ExactMode;
/** Whether `value` (an attribute's text) is one that setting `name` takes: one of its words, or a number. */
export function takesValue(name: string, value: unknown): boolean;
