// The viewer's tunables, in one place: every one a named setting with its default here.
// PatchwaveLoader.setSettings({ ... }) (or its named setters) changes them for the models
// it loads next; <patchwave-viewer> maps its attributes onto them. No three.js here, so
// the scheduler and the Node tests read the same defaults.
export const DEFAULT_SETTINGS = Object.freeze({
  // Bytes of the first request: the header, the index and, after them, the start of the
  // base (a longer index costs one request more; the module says how long it is).
  indexGuess: 2048,
  // Range requests open at once.
  maxInFlight: 3,
  // A stream request that fails (network, HTTP error) is made again this many times,
  // from where its bytes stopped, before the stream is given up ...
  retries: 3,
  // ... the k-th time after retryDelayMs x 2^k milliseconds.
  retryDelayMs: 250,
  // A stream request ends at the first truncation point at least minRequest bytes ahead
  // of what has arrived, and at most maxRequest bytes ahead (smaller requests stop
  // closer to what the view needs; larger ones cost fewer round trips).
  minRequest: 1024,
  maxRequest: 65536,
  // A stream is not refined further once the bound on the displacement it still lacks
  // projects below this many pixels (0: fetch everything). At 1.5, the default view of
  // the horse, venus, bunny and the sample at 800x600 ends with under 1 % of the model's
  // pixels differing from full detail by more than 24/255 (web/docs/measure.mjs).
  pixelThreshold: 1.5,
  // Geomorph between two surfaces, milliseconds (0: none).
  morphMs: 250,
  // The finest depth shown (0: the base mesh only).
  maxDepth: Infinity,
  // Decoding workers; each serves several models.
  workerLimit: 2,
  // The exact tail (the input through Draco, when the bundle has one): 'auto' fetches it
  // once every wanted stream is in and the remesh's error still projects above
  // pixelThreshold; 'always' right after the base; 'never' keeps the streams' surface.
  exact: 'auto',
});

// Settings that are one of a few words, and those words.
const CHOICES = { exact: ['auto', 'always', 'never'] };

// Settings counted in whole units, and the least each may be (as the loader's setters
// always clamped them).
const WHOLE = { indexGuess: 1, maxInFlight: 1, workerLimit: 1, retries: 0, retryDelayMs: 0, minRequest: 1, maxRequest: 1 };

// `settings` with `changes` applied (known names only; whole-unit ones clamped).
export function withSettings(settings, changes) {
  const out = { ...settings };
  for (const [name, value] of Object.entries(changes ?? {})) {
    if (!(name in DEFAULT_SETTINGS)) throw new Error(`patchwave: unknown setting ${name}`);
    if (name in CHOICES) out[name] = choiceOf(name, value);
    else out[name] = name in WHOLE ? Math.max(WHOLE[name], Number(value) | 0) : Number(value);
  }
  return out;
}

// Whether `value` (an attribute's text) is one that setting `name` takes: one of its
// words, or a number.
export function takesValue(name, value) {
  if (name in CHOICES) return CHOICES[name].includes(String(value));
  return String(value).trim() !== '' && !Number.isNaN(Number(value));
}

// `value` as one of the words of setting `name` (true and false: 'always' and 'never').
export function choiceOf(name, value) {
  const word = value === true ? 'always' : value === false ? 'never' : String(value);
  if (!CHOICES[name].includes(word)) throw new Error(`patchwave: ${name} must be ${CHOICES[name].join(', ')}, not ${value}`);
  return word;
}
