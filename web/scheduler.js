// Which stream bytes to fetch next. Pure JavaScript (no three.js), so it runs in Node tests.
//
// A bundle's refinement data is a list of streams: one per patch and one per seam between
// two patches. Each has a byte range in the file and a truncation table (prefix length ->
// estimated RMS error and a bound on the displacement still missing, world units). The
// scheduler ranks the prefixes still missing:
//   1. streams of the region of interest (the selected patches and their seams) first;
//   2. then by screen-space error: the bound left after what has arrived, projected to
//      pixels at the stream's distance, weighted by its box's projected size;
// and skips streams whose box is outside the view frustum, whose patch faces away from
// the eye (normal cone) or is hidden behind others (no pixel of it in a render), and
// streams whose bound already projects below a pixel threshold: what they lack cannot
// be seen.
import { DEFAULT_SETTINGS } from './settings.js';

// Streams of an index (the wasm module's plain objects). Patch k is 'p<k>', seam k 's<k>';
// `stream` is the decoder's number (patches first, then seams).
export function streamsOf(index) {
  const streams = index.patches.map((p, k) => ({
    id: `p${k}`, stream: p.stream ?? k, kind: 'patch', patches: [k], offset: p.offset, length: p.length,
    truncation: p.truncation?.length ? p.truncation : [{ bytes: p.length, rmsError: 0 }],
    box: p.box, cone: p.cone, cluster: p.cluster, complete: p.complete ?? true,
  }));
  for (const [k, s] of (index.seams ?? []).entries()) {
    const patches = s.patches ?? [s.a, s.b].filter((x) => x !== undefined);
    streams.push({
      id: `s${k}`, stream: s.stream ?? index.patches.length + k, kind: 'seam', patches, offset: s.offset, length: s.length,
      truncation: s.truncation?.length ? s.truncation : [{ bytes: s.length, rmsError: 0 }],
      box: s.box ?? unionBox(patches.map((p) => index.patches[p].box)),
      cone: s.cone ?? { axis: [0, 0, 1], cos: -1 }, cluster: Math.max(...patches.map((p) => index.patches[p].cluster)),
      complete: s.complete ?? true,
    });
  }
  return streams;
}

function unionBox(boxes) {
  const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
  for (const b of boxes) for (let i = 0; i < 3; i++) {
    min[i] = Math.min(min[i], b.min[i]);
    max[i] = Math.max(max[i], b.max[i]);
  }
  return { min, max };
}

// The displacement a stream still lacks after `bytes` of it: the bound (maxError, the
// largest distance a vertex of its region still moves) of the longest truncation point
// at or below it (before the first point: a bit more than the first point's); the last
// point's (0) once the stream is whole. Tables without bounds give their RMS estimate.
export function errorAt(stream, bytes) {
  const t = stream.truncation;
  const bound = (point) => point.maxError ?? point.rmsError;
  if (bytes >= stream.length) return bound(t[t.length - 1]);
  let error = bound(t[0]) * 2 + 1e-12;
  for (const point of t) {
    if (point.bytes <= bytes) error = bound(point);
    else break;
  }
  return error;
}

// The displacement a stream lacks of the remesh's surface after `bytes` of it (what the
// exact tail may still add): errorAt, but a stream the encoder cut short (rate control;
// `complete` false), once whole, still lacks what the cut left out: at most the bound of
// the point before the cut (a cut stream's points before it are the uncut stream's).
export function remeshErrorAt(stream, bytes) {
  const t = stream.truncation;
  if (bytes < stream.length || stream.complete !== false || t.length < 2) return errorAt(stream, bytes);
  return t[t.length - 2].maxError ?? t[t.length - 2].rmsError;
}

// The end (exclusive, stream-relative) of the next request from `received`: the next
// truncation point at least `minRequest` ahead, at most `maxRequest` ahead.
export function nextEnd(stream, received, { minRequest = DEFAULT_SETTINGS.minRequest, maxRequest = DEFAULT_SETTINGS.maxRequest } = {}) {
  const limit = Math.min(stream.length, received + maxRequest);
  for (const point of stream.truncation) {
    if (point.bytes >= received + minRequest) return Math.min(point.bytes, limit);
  }
  return limit;
}

function boxCentreRadius(box) {
  const c = [0, 1, 2].map((i) => (box.min[i] + box.max[i]) / 2);
  const r = Math.hypot(...[0, 1, 2].map((i) => (box.max[i] - box.min[i]) / 2));
  return { c, r };
}

// A distance (world units) in pixels where a view sees it largest in `box`: at the
// nearest point of the box's bounding sphere (view: {eye, focalPx}).
export function projectedError(error, box, view) {
  const { c, r } = boxCentreRadius(box);
  const dist = Math.max(1e-9, Math.hypot(c[0] - view.eye[0], c[1] - view.eye[1], c[2] - view.eye[2]) - r);
  return (error * view.focalPx) / dist;
}

// Planes as [nx, ny, nz, d] with the inside where n·x + d >= 0 (three.js's Frustum).
export function boxInFrustum(box, planes) {
  for (const [nx, ny, nz, d] of planes) {
    const x = nx > 0 ? box.max[0] : box.min[0];
    const y = ny > 0 ? box.max[1] : box.min[1];
    const z = nz > 0 ? box.max[2] : box.min[2];
    if (nx * x + ny * y + nz * z + d < 0) return false;
  }
  return true;
}

// True if every normal in the cone points away from the eye over the whole box:
// the angle between the axis and the direction from the eye to the box, less the box's
// angular radius, exceeds 90° plus the cone's half-angle.
export function facesAway(box, cone, eye) {
  if (!cone || cone.cos <= 0) return false;  // half-angle >= 90°: some part may face the eye
  const { c, r } = boxCentreRadius(box);
  const v = [c[0] - eye[0], c[1] - eye[1], c[2] - eye[2]];
  const dist = Math.hypot(...v);
  if (dist <= r) return false;
  const cosToBox = (cone.axis[0] * v[0] + cone.axis[1] * v[1] + cone.axis[2] * v[2]) / dist;
  const half = Math.acos(Math.min(1, cone.cos));
  const spread = Math.asin(Math.min(1, r / dist));
  // Facing away: angle(axis, eye->box) < 90° - half - spread.
  const limit = Math.PI / 2 - half - spread;
  return limit > 0 && Math.acos(Math.max(-1, Math.min(1, cosToBox))) < limit;
}

// The ranked list of requests to make. `state`: Map id -> {received, busy, failed}.
// view: {eye, planes, focalPx (pixels per world unit at distance 1), roi: Set of patch
// numbers, suppressed: Set of stream ids, hidden: Set of patch numbers, pixelThreshold}.
export function plan(streams, state, view, options = {}) {
  const threshold = view.pixelThreshold ?? DEFAULT_SETTINGS.pixelThreshold;
  const wanted = [];
  for (const s of streams) {
    const st = state.get(s.id) ?? { received: 0 };
    if (st.failed || st.received >= s.length || view.suppressed?.has(s.id)) continue;
    const roi = s.patches.some((p) => view.roi?.has(p));
    // Threshold 0 is full detail: everything, in view or not (the reference renders).
    const visible = threshold <= 0 || isVisible(s, view);
    const pixels = projectedError(2 * boxCentreRadius(s.box).r, s.box, view);
    const errorPx = projectedError(errorAt(s, st.received), s.box, view);
    const score = errorPx * pixels;
    if (!roi && (!visible || errorPx < threshold)) continue;
    wanted.push({
      stream: s, roi, visible, errorPx, score,
      start: st.received, end: nextEnd(s, st.received, options), busy: !!st.busy,
    });
  }
  wanted.sort((a, b) => (b.roi - a.roi) || (b.score - a.score));
  return wanted;
}

// Whether a view may see a stream: its box in the frustum, not every normal facing away,
// and not every patch it refines hidden (view.hidden: patches a render of the surface
// showed no pixel of, behind others).
function isVisible(s, view) {
  if (view.hidden?.size && s.patches.every((p) => view.hidden.has(p))) return false;
  return !view.planes || (boxInFrustum(s.box, view.planes) && !facesAway(s.box, s.cone, view.eye));
}

// The streams a view culls: outside the frustum, facing away, or hidden.
export function culled(streams, view) {
  if (!view?.planes) return [];
  return streams.filter((s) => !isVisible(s, view)).map((s) => s.id);
}
