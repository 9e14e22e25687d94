// The camera as <model-viewer> describes it: `camera-orbit` "theta phi radius" (azimuth
// about the up axis from the front, polar angle from the up axis, distance), defaults
// "0deg 75deg 105%"; `camera-target` "x y z" ("auto": the centre of the bounding box);
// `field-of-view` (vertical, "auto" = 30deg); `min-camera-orbit` / `max-camera-orbit`
// (limits, "auto" for each part). Angles in deg or rad, radii and targets in m, cm, mm
// (model units) or, for the radius, % of the distance that fits the bounding sphere.
// `up` is our addition: "y" (glTF's convention, the default) or "z" (scans stored z-up,
// whose front is then -y). No three.js here: the Node tests read it.

export const DEFAULT_ORBIT = '0deg 75deg 105%';
export const DEFAULT_FOV_DEG = 30;
const DEFAULT_MIN_ORBIT = { theta: -Infinity, phi: (22.5 * Math.PI) / 180, radius: null };
const DEFAULT_MAX_ORBIT = { theta: Infinity, phi: (157.5 * Math.PI) / 180, radius: null };
// Default zoom limits, times the framing distance.
const MIN_RADIUS_SHARE = 0.02, MAX_RADIUS_SHARE = 3;

const ANGLE = { deg: Math.PI / 180, rad: 1, '': 1 };
const LENGTH = { m: 1, cm: 0.01, mm: 0.001, '': 1 };

// One value with its unit, or 'auto' (null); `units` the units allowed.
function parseValue(text, units, allowPercent = false) {
  if (text === undefined || text === 'auto') return null;
  const m = /^(-?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?|-?Infinity)(deg|rad|m|cm|mm|%)?$/i.exec(text);
  if (!m) return undefined;
  const unit = (m[2] ?? '').toLowerCase();
  if (unit === '%') return allowPercent ? { percent: Number(m[1]) } : undefined;
  if (!(unit in units)) return undefined;
  return Number(m[1]) * units[unit];
}

// {theta, phi, radius} from an orbit string: radians, and the radius as {percent} or a
// length (null: auto); parts missing, 'auto' or malformed take `fallback`'s.
export function parseOrbit(text, fallback) {
  const parts = String(text ?? '').trim().split(/\s+/);
  const pick = (i, units, key, percent) => {
    const v = parseValue(parts[i] || undefined, units, percent);
    return v === undefined || v === null ? fallback[key] : v;
  };
  return { theta: pick(0, ANGLE, 'theta'), phi: pick(1, ANGLE, 'phi'), radius: pick(2, LENGTH, 'radius', true) };
}

export function defaultOrbit() {
  return parseOrbit(DEFAULT_ORBIT, { theta: 0, phi: (75 * Math.PI) / 180, radius: { percent: 105 } });
}
export const orbitLimits = (min, max) => ({
  min: parseOrbit(min, DEFAULT_MIN_ORBIT), max: parseOrbit(max, DEFAULT_MAX_ORBIT),
});

// The target point: each of x, y, z a length or 'auto' (the box centre's).
export function parseTarget(text, centre) {
  const parts = String(text ?? '').trim().split(/\s+/);
  return centre.map((c, i) => {
    const v = parseValue(parts[i] || undefined, LENGTH);
    return v === undefined || v === null ? c : v;
  });
}

// The vertical field of view in radians ('auto' or malformed: 30deg).
export function parseFov(text) {
  const v = parseValue(String(text ?? 'auto').trim(), ANGLE);
  return v && v > 0 && v < Math.PI ? v : (DEFAULT_FOV_DEG * Math.PI) / 180;
}

// The bounding sphere of a box {min, max}: its centre and half its diagonal.
export function boundingSphere(box) {
  const centre = [0, 1, 2].map((i) => (box.min[i] + box.max[i]) / 2);
  const radius = Math.hypot(...[0, 1, 2].map((i) => (box.max[i] - box.min[i]) / 2));
  return { centre, radius };
}

// The distance at which a sphere of `radius` fills the view: it touches the narrower of
// the vertical (fov) and horizontal (from the aspect) fields of view.
export function framingDistance(radius, fov, aspect) {
  const half = Math.min(fov / 2, Math.atan(Math.tan(fov / 2) * aspect));
  return radius / Math.sin(half);
}

// A radius ({percent} of the framing distance, a length, or null: `auto`) in model units.
export function radiusOf(radius, framing, auto) {
  if (radius === null || radius === undefined) return auto;
  return typeof radius === 'object' ? (radius.percent / 100) * framing : radius;
}

// Zoom limits in model units.
export function radiusLimits(limits, framing) {
  return {
    min: radiusOf(limits.min.radius, framing, MIN_RADIUS_SHARE * framing),
    max: radiusOf(limits.max.radius, framing, MAX_RADIUS_SHARE * framing),
  };
}

// Rotation taking the y-up frame to the model's: identity for y, +90 degrees about x for
// z (y goes to z, the front z to -y).
export function upFrame(up) {
  return up === 'z' ? ([x, y, z]) => [x, -z, y] : (v) => v;
}

// The camera's offset from the target for an orbit (theta, phi in radians, distance d).
export function orbitOffset(theta, phi, d, up = 'y') {
  const s = Math.sin(phi);
  return upFrame(up)([d * s * Math.sin(theta), d * Math.cos(phi), d * s * Math.cos(theta)]);
}
