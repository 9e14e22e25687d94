// Bytes at a PSNR, read off measured (bytes, PSNR) points: their Pareto front (a point with
// more bytes and no more PSNR than another is not a choice anyone makes: Draco's bytes are
// not always monotone in qp), then linear interpolation in (log bytes, PSNR) between the two
// points around the target. An estimate is { bytes, kind, at } with kind
//   'exact'        interpolated between two measured points;
//   'first'        the cheapest point already reaches it (ours: the base, fewer bytes do not
//                  decode; Draco: "below qp 6", at most that many bytes);
//   'not reached'  the best point stays below (Draco: "above qp 16", more bytes than qp 16's,
//                  or above the last qp measured past it: measure.mjs goes on to qp 30
//                  where the full stream passes qp 16);
// and `at` the point the bound comes from. A ratio is { value, bound } with bound '=', '<='
// or '>=' (the true ratio is at most / at least value), or null when ours is not reached.
// PSNRs of 200 dB and more are exact decodes up to rounding (plane.off and cube-meshed.off
// decode to 340 dB, whatever the rate): they count as infinite.

export const levels = [60, 70, 80];
export const exactPsnr = 200;
export const psnrValue = (psnr) => (psnr >= exactPsnr ? Infinity : psnr);

export function paretoFront(points) {
  const ps = points.filter((p) => typeof p.psnr === 'number' && !Number.isNaN(p.psnr))
    .map((p) => ({ ...p, psnr: psnrValue(p.psnr) }))
    .sort((a, b) => a.bytes - b.bytes || b.psnr - a.psnr);
  const front = [];
  for (const p of ps) if (!front.length || p.psnr > front[front.length - 1].psnr) front.push(p);
  return front;
}

// points: [{ bytes, psnr }]; the least bytes that reach `target` on their Pareto front.
export function bytesAt(points, target) {
  const ps = paretoFront(points);
  if (!ps.length) return null;
  const i = ps.findIndex((p) => p.psnr >= target);
  if (i < 0) return { bytes: ps[ps.length - 1].bytes, kind: 'not reached', at: ps[ps.length - 1] };
  if (i === 0) return { bytes: ps[0].bytes, kind: 'first', at: ps[0] };
  const a = ps[i - 1], b = ps[i];
  if (!Number.isFinite(b.psnr)) return { bytes: b.bytes, kind: 'exact', at: b };  // no slope into an exact decode
  const t = (target - a.psnr) / (b.psnr - a.psnr);
  return { bytes: Math.exp(Math.log(a.bytes) + t * Math.log(b.bytes / a.bytes)), kind: 'exact', at: b };
}

// ours / Draco from two estimates (ours: a bundle; Draco: its qp curve).
export function ratioOf(ours, draco) {
  if (!ours || ours.kind === 'not reached' || !draco) return null;
  const value = ours.bytes / draco.bytes;
  if (draco.kind === 'first') return { value, bound: '>=' };        // Draco needs at most qp 6's bytes
  if (draco.kind === 'not reached') return { value, bound: '<=' };  // Draco needs more than its last qp's
  return { value, bound: '=' };
}

// Whether a ratio is at most `limit`: true, false, or null when its bound cannot tell.
export function ratioAtMost(r, limit) {
  if (!r) return false;
  if (r.bound === '=') return r.value <= limit;
  if (r.bound === '<=') return r.value <= limit ? true : null;
  return r.value > limit ? false : null;
}

export function median(xs) {
  const s = xs.filter((x) => x !== null && x !== undefined && !Number.isNaN(x)).sort((a, b) => a - b);
  if (!s.length) return null;
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

// A refusal the issue allows: a point cloud or an empty file.
export const allowedRefusal = (reason) => /holds no faces|file is empty/.test(reason ?? '');

// The numbers of one measured mesh: full stream, bytes at each level (ours and Draco's),
// Draco's bytes at our full stream's PSNR, and the ratios.
export function analyseMesh(r) {
  const a = { name: r.name, vertices: r.input.vertices ?? null, faces: r.input.faces ?? null };
  a.isMesh = Boolean(r.input.faces);
  a.refused = !r.encode.ok;
  a.reason = r.encode.ok ? null : r.encode.reason;
  const dracoPoints = [...(r.draco?.rows ?? []), ...(r.dracoHigh?.rows ?? [])].filter((p) => p.bytes !== undefined);
  a.draco = {};
  for (const L of levels) a.draco[L] = dracoPoints.length ? bytesAt(dracoPoints, L) : null;
  if (!r.encode.ok || !r.full || r.full.error || !r.points) {
    a.decodeError = r.full?.error ?? null;
    return a;
  }
  a.full = { psnr: psnrValue(r.full.psnr), bytes: r.bundle.fileSize, used: r.full.used };
  const points = r.points.filter((p) => !p.error).map((p) => ({ bytes: p.used, psnr: p.psnr }));
  a.ours = {};
  for (const L of levels) a.ours[L] = bytesAt(points, L);
  a.draco.full = dracoPoints.length ? bytesAt(dracoPoints, a.full.psnr) : null;
  a.ratio = {};
  for (const L of [60, 70]) a.ratio[L] = ratioOf(a.ours[L], a.draco[L]);
  a.ratio.full = ratioOf({ bytes: a.full.bytes, kind: 'exact' }, a.draco.full);
  return a;
}

// Counts of a target over meshes: met, not met, undetermined (a bound that cannot tell).
function tally(rows, test) {
  const t = { met: 0, notMet: 0, undetermined: 0, total: rows.length, failing: [], undeterminedNames: [] };
  for (const row of rows) {
    const v = test(row);
    if (v === true) ++t.met;
    else if (v === false) { ++t.notMet; t.failing.push(row.name); }
    else { ++t.undetermined; t.undeterminedNames.push(row.name); }
  }
  return t;
}

// The targets, each with its numbers; `rows` from analyseMesh.
export function targets(rows) {
  const meshes = rows.filter((a) => a.isMesh);
  const encoded = rows.filter((a) => a.full);
  const refused = rows.filter((a) => a.refused);
  const badRefusals = refused.filter((a) => !allowedRefusal(a.reason));
  const psnrOf = (a) => (a.full ? a.full.psnr : -Infinity);
  const large = meshes.filter((a) => a.vertices >= 5000);
  return {
    rows: rows.length, meshes: meshes.length, encoded: encoded.length, refused, badRefusals,
    psnr80: tally(meshes, (a) => psnrOf(a) >= 80),
    psnr75: tally(meshes, (a) => psnrOf(a) >= 75),
    below70: encoded.filter((a) => a.full.psnr < 70).length,
    half70: tally(large, (a) => ratioAtMost(a.ratio?.[70], 0.5)),
    full105: tally(meshes, (a) => ratioAtMost(a.ratio?.full, 1.05)),
    smaller: tally(encoded, (a) => (a.ratio?.full ? ratioAtMost(a.ratio.full, 1) : false)),
    medianPsnr: median(encoded.map((a) => a.full.psnr)),
    medianRatioFull: median(encoded.filter((a) => a.ratio?.full).map((a) => a.ratio.full.value)),
    ratiosFull: encoded.filter((a) => a.ratio?.full).length,
  };
}
