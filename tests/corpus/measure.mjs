// One mesh of the wild corpus through the patchwave tool and Draco's: its description
// (`info --json`), the encode with the defaults, the bundle's index, the whole stream and
// decodes of prefixes (`decode --bytes N`) measured against the original (`metric`), and
// Draco's curve at qp 6..16 (and on to qp 30 where the full stream passes qp 16). Each step's result is kept in OUT/cache/MESH.json under a key
// (the tool's mtime and the mesh, or the Draco tools and the mesh), so --reuse redoes only
// what changed.
import { execFile } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, readFileSync, renameSync, statSync, unlinkSync, writeFileSync } from 'node:fs';
import { basename, delimiter, extname, join } from 'node:path';

import { exactPsnr } from './analyse.mjs';

export const dracoQps = [6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16];
// Past qp 16, only for a bundle whose full stream goes beyond Draco's qp 16 (semi-regular
// inputs at their float precision): qp 17.. until Draco reaches that PSNR, at most 30.
export const dracoHighQps = [17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30];
// Chunk kinds this benchmark knows; others are listed in the report (their bytes count as
// any other: a prefix is measured by what it decodes to).
export const knownChunkKinds = ['base', 'patch', 'seam'];
// Formats draco_encoder reads as meshes; the others are converted to PLY by `patchwave
// convert` first (Draco reads STL too, but as a triangle soup: three vertices a face).
const dracoFormats = ['.ply', '.obj'];

// Runs a command; never throws (a refusal is a result).
export function exec(cmd, argv) {
  return new Promise((ok) => {
    execFile(cmd, argv, { maxBuffer: 1 << 28 }, (err, stdout, stderr) => {
      ok({ code: err ? (typeof err.code === 'number' ? err.code : 1) : 0, stdout, stderr, message: err?.message });
    });
  });
}
async function checked(cmd, argv) {
  const r = await exec(cmd, argv);
  if (r.code !== 0) throw new Error(`${basename(cmd)} ${argv.join(' ')}: ${(r.stderr || r.stdout).trim() || r.message}`);
  return r.stdout;
}
// The tool's one-line reason: its last "patchwave: error: ..." line, the mesh's path as its name.
const reasonOf = (stderr, path, name) => {
  const lines = stderr.trim().split('\n').filter((l) => l.startsWith('patchwave: error: '));
  const line = lines.length ? lines[lines.length - 1].slice('patchwave: error: '.length) : stderr.trim();
  return line.split(path).join(name);
};

// A program on PATH, or null.
export function which(program) {
  for (const dir of (process.env.PATH ?? '').split(delimiter)) {
    const p = join(dir, program);
    if (dir && existsSync(p)) return p;
  }
  return null;
}
const sha1 = (file) => createHash('sha1').update(readFileSync(file)).digest('hex');
const remove = (...files) => { for (const f of files) if (existsSync(f)) unlinkSync(f); };

// Step results of one mesh, kept between runs under their keys (an infinite PSNR as "inf").
const toJson = (k, v) => (v === Infinity ? 'inf' : v);
const fromJson = (k, v) => (v === 'inf' ? Infinity : v);
class Cache {
  constructor(file, reuse) {
    this.file = file;
    this.data = reuse && existsSync(file) ? JSON.parse(readFileSync(file, 'utf8'), fromJson) : {};
  }
  drop(section) { delete this.data[section]; }
  async step(section, key, fn) {
    const hit = this.data[section];
    if (hit && hit.key === key) return hit.value;
    const value = await fn();
    this.data[section] = { key, value };
    writeFileSync(`${this.file}.tmp`, JSON.stringify(this.data, toJson));
    renameSync(`${this.file}.tmp`, this.file);
    return value;
  }
}

async function metric(ctx, original, mesh) {
  const j = JSON.parse(await checked(ctx.bin, ['metric', original, mesh, '--json', ...ctx.metricArgs]));
  return { psnr: j.psnr === 'inf' ? Infinity : j.psnr, rms: j.rms, hausdorff: j.hausdorff };
}

// The original as `patchwave info --json` describes it, or the tool's reason when it cannot.
async function inputInfo(ctx, mesh, name) {
  const r = await exec(ctx.bin, ['info', mesh, '--json']);
  if (r.code !== 0) return { error: reasonOf(r.stderr, mesh, name) };
  const j = JSON.parse(r.stdout);
  const keys = ['vertices', 'faces', 'components', 'boundary_loops', 'genus', 'non_manifold_edges',
                'non_manifold_vertices', 'misoriented_edges', 'unreferenced_vertices', 'degenerate_faces',
                'subdivision_levels', 'bbox_diagonal'];
  return Object.fromEntries(keys.map((k) => [k, j[k]]));
}

// `patchwave encode MESH -o MESH.pwb` with no options, and what it printed.
async function encode(ctx, mesh, name, pwb) {
  const t0 = Date.now();
  const r = await exec(ctx.bin, ['encode', mesh, '-o', pwb]);
  const seconds = (Date.now() - t0) / 1000;
  if (r.code !== 0) {
    remove(pwb);
    return { ok: false, reason: reasonOf(r.stderr, mesh, name), seconds };
  }
  const lines = r.stdout.split('\n').map((l) => l.trim());
  const after = (prefix) => lines.filter((l) => l.startsWith(prefix)).map((l) => l.slice(prefix.length));
  const remeshLine = lines.find((l) => l.startsWith('remeshing error'));
  return {
    ok: true, seconds,
    remeshed: lines.some((l) => l.endsWith('irregular, remeshed first')),
    repaired: after('repaired: '),
    notes: after('note: '),
    remeshPsnr: remeshLine ? Number(/PSNR ([-\d.]+) dB/.exec(remeshLine)?.[1]) : null,
    topology: after('topology: ')[0] ?? null,
    flipped: lines.find((l) => l.includes('flipped faces:'))?.replace(/.*flipped faces: /, '') ?? null,
    warnings: r.stderr.trim() ? r.stderr.trim().split('\n') : [],
  };
}

// The bundle's index: its size, its fixed part (header, index and base: the least a decode
// reads), its chunks by kind and the remeshing record.
async function bundleInfo(ctx, pwb) {
  const j = JSON.parse(await checked(ctx.bin, ['info', pwb, '--json']));
  const kinds = {};
  for (const c of j.chunks) kinds[c.kind] = (kinds[c.kind] ?? 0) + 1;
  const base = j.chunks.find((c) => c.kind === 'base');
  const first = Math.min(...j.chunks.map((c) => c.offset));
  return {
    fileSize: j.file_size, fixed: base ? base.offset + base.length : first, kinds,
    unknownKinds: Object.keys(kinds).filter((k) => !knownChunkKinds.includes(k)),
    levels: j.levels, baseVertices: j.base_vertices, baseFaces: j.base_faces,
    patches: j.patches.length, seams: j.seams.length,
    remesh: j.remesh ? { psnr: j.remesh.psnr, vertices: j.remesh.vertices, repairs: j.remesh.repairs,
                         flipped: j.remesh.flipped_faces } : null,
  };
}

// Decodes (whole, or --bytes N), measures against the original (unless it decoded to the
// same mesh as `known`, whose measure it takes), removes the decoded mesh.
async function decodePoint(ctx, original, pwb, decoded, extra, known = null) {
  const r = await exec(ctx.bin, ['decode', pwb, '-o', decoded, ...extra]);
  if (r.code !== 0) return { error: reasonOf(r.stderr, pwb, basename(pwb)) };
  const m = /: (\d+) vertices, (\d+) faces from (\d+) of (\d+) bytes/.exec(r.stdout);
  const hash = sha1(decoded);
  const same = known && known.hash === hash;
  const e = same ? { psnr: known.psnr, rms: known.rms, hausdorff: known.hausdorff } : await metric(ctx, original, decoded);
  remove(decoded);
  return { used: Number(m[3]), vertices: Number(m[1]), faces: Number(m[2]), hash, ...e, ...(same ? { sameAsWhole: true } : {}),
           warnings: r.stderr.trim() ? r.stderr.trim().split('\n') : [] };
}

// Log-spaced budgets from the fixed bytes to the file size, both included.
export function budgets(fixed, size, count) {
  if (size <= fixed) return [size];
  const out = [];
  for (let k = 0; k < count; ++k) out.push(Math.round(Math.exp(Math.log(fixed) + (k / (count - 1)) * Math.log(size / fixed))));
  return [...new Set(out)];
}

// The prefixes' curve: decode --bytes N at log-spaced N; the file size's decode is the whole
// stream's when both decode to the same mesh (its metric is then not run twice).
async function prefixCurve(ctx, original, pwb, name, bundle, full) {
  const points = [];
  for (const n of budgets(bundle.fixed, bundle.fileSize, ctx.points)) {
    const decoded = join(ctx.work, `${name}.bytes.ply`);
    points.push({ bytes: n, ...(await decodePoint(ctx, original, pwb, decoded, ['--bytes', String(n)], full)) });
  }
  return points;
}

// Draco at `qps` (-cl 7; default 6..16) on the original, each decoded and measured
// against it, until a PSNR of `until`. ctx: { bin, work, draco: { encoder, decoder }, metricArgs }.
export async function dracoCurve(ctx, original, name, qps = dracoQps, until = Infinity) {
  let input = original;
  if (!dracoFormats.includes(extname(original).toLowerCase())) {
    input = join(ctx.work, `${name}.input.ply`);
    await checked(ctx.bin, ['convert', original, '-o', input]);
  }
  const rows = [];
  for (const qp of qps) {
    if (rows.some((row) => row.psnr >= until)) break;
    const drc = join(ctx.work, `${name}.q${qp}.drc`), back = join(ctx.work, `${name}.q${qp}.ply`);
    const enc = await exec(ctx.draco.encoder, ['-i', input, '-o', drc, '-cl', '7', '-qp', String(qp)]);
    const dec = enc.code === 0 ? await exec(ctx.draco.decoder, ['-i', drc, '-o', back]) : enc;
    if (dec.code !== 0) {
      rows.push({ qp, error: (dec.stderr || dec.stdout).trim().split('\n').pop() });
    } else {
      rows.push({ qp, bytes: statSync(drc).size, ...(await metric(ctx, original, back)) });
    }
    remove(drc, back);
  }
  if (input !== original) remove(input);
  return { converted: input !== original, rows };
}

// Every step for one mesh; ctx: { bin, binKey, draco: { encoder, decoder, key }, work,
// cacheDir, reuse, points, metricArgs }.
export async function measureMesh(ctx, mesh) {
  const name = basename(mesh);
  const st = statSync(mesh);
  const meshKey = `${st.size}:${st.mtimeMs}`, key = `${ctx.binKey}|${meshKey}`;
  const cache = new Cache(join(ctx.cacheDir, `${name}.json`), ctx.reuse);
  const t0 = Date.now();
  const r = { name, fileBytes: st.size };
  r.input = await cache.step('input', key, () => inputInfo(ctx, mesh, name));
  const pwb = join(ctx.work, `${name}.pwb`);
  if (!existsSync(pwb) && cache.data.encode?.value?.ok) cache.drop('encode');
  r.encode = await cache.step('encode', key, () => encode(ctx, mesh, name, pwb));
  try {
    const dracoKey = `${ctx.draco.key}|${meshKey}|${dracoQps.join(',')}|${dracoFormats.join(',')}|${ctx.metricArgs.join(' ')}`;
    if (r.input.faces) r.draco = await cache.step('draco', dracoKey, () => dracoCurve(ctx, mesh, name));
    if (r.encode.ok) {
      const bundleKey = `${key}|${sha1(pwb)}|${ctx.metricArgs.join(' ')}`;
      r.bundle = await cache.step('bundle', bundleKey, () => bundleInfo(ctx, pwb));
      r.full = await cache.step('full', bundleKey, () => decodePoint(ctx, mesh, pwb, join(ctx.work, `${name}.whole.ply`), []));
      r.points = await cache.step('points', `${bundleKey}|${ctx.points}`, () => prefixCurve(ctx, mesh, pwb, name, r.bundle, r.full));
      // Draco further up, where the full stream passes qp 16 short of an exact decode.
      const top = Math.max(...(r.draco?.rows ?? []).map((row) => row.psnr ?? -Infinity));
      const want = r.full?.psnr;
      if (typeof want === 'number' && want > top && want < exactPsnr) {
        const until = Math.ceil(want);
        r.dracoHigh = await cache.step('dracoHigh', `${dracoKey}|${dracoHighQps.join(',')}|until ${until}`,
          () => dracoCurve(ctx, mesh, name, dracoHighQps, until));
      }
    }
  } catch (e) {
    r.error = e.message;  // a step that should not fail (a metric, an index): in the report's notes
  }
  r.seconds = (Date.now() - t0) / 1000;
  return r;
}
