// The paper's experiments (Fig. 7, 8, 10, Table 1) from the patchwave tool, written to
// OUT/report.md with hand-written SVG plots. Usage (see README.md here):
//   node tests/experiments/report.mjs [OUT] [--models horse,venus,bunny,bunny_sgim_sr7]
//        [--samples N] [--jobs J] [--patch-args '--max-patch-faces 0'] [--roi-args '--max-patch-faces -1']
// PATCHWAVE_BIN (default build/bin/patchwave) and PATCHWAVE_DATA (default ../shared/data).
import { execFile } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, renameSync, unlinkSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const flag = (name, fallback) => {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  const v = args[i + 1];
  args.splice(i, 2);
  return v;
};
const modelNames = flag('--models', 'horse,venus,bunny,bunny_sgim_sr7').split(',');
const samples = Number(flag('--samples', '300000'));  // per surface, for Fig. 7 and 8
const jobs = Number(flag('--jobs', '2'));
// --reuse: keep remeshed meshes and bundles already in OUT (same tool, same options).
const reuse = args.includes('--reuse') ? (args.splice(args.indexOf('--reuse'), 1), true) : false;
const out = resolve(args[0] ?? join(repo, 'build/report'));
const bin = resolve(process.env.PATCHWAVE_BIN ?? join(repo, 'build/bin/patchwave'));
const data = resolve(process.env.PATCHWAVE_DATA ?? join(repo, '../shared/data'));
if (!existsSync(bin)) throw new Error(`${bin}: no patchwave tool (bash .ci/build native)`);
if (!existsSync(data)) throw new Error(`${data}: no shared meshes (set PATCHWAVE_DATA)`);
mkdirSync(out, { recursive: true });
const started = Date.now();
const log = (...m) => console.log(`[${((Date.now() - started) / 1000).toFixed(0)} s]`, ...m);

function run(...argv) {
  return new Promise((ok, fail) => {
    execFile(bin, argv, { maxBuffer: 1 << 28 }, (err, stdout, stderr) => {
      if (err) fail(new Error(`patchwave ${argv.join(' ')}: ${stderr.trim() || err.message}`));
      else ok(stdout);
    });
  });
}
// Runs fn over items, `jobs` at a time, results in item order.
async function pool(items, fn) {
  const results = new Array(items.length);
  let next = 0;
  const worker = async () => {
    while (next < items.length) {
      const i = next++;
      results[i] = await fn(items[i], i);
    }
  };
  await Promise.all(Array.from({ length: Math.min(jobs, items.length) }, worker));
  return results;
}
const rel = (p) => p.startsWith(out + '/') ? p.slice(out.length + 1) : p.startsWith(data + '/') ? `DATA/${p.slice(data.length + 1)}` : p;

async function metric(ref, mesh, extra = []) {
  const j = JSON.parse(await run('metric', ref, mesh, '--json', ...extra));
  return { rms: j.rms, hausdorff: j.hausdorff, psnr: j.psnr === 'inf' ? Infinity : j.psnr, diagonal: j.diagonal };
}
async function decode(bundle, outMesh, opts) {
  const text = await run('decode', bundle, '-o', outMesh, ...opts);
  const m = /from (\d+) of (\d+) bytes/.exec(text);
  return { bytes: Number(m[1]), fileBytes: Number(m[2]) };
}
async function bundleInfo(bundle) {
  const j = JSON.parse(await run('info', bundle, '--json'));
  const base = j.chunks.find((c) => c.kind === 'base');
  return { ...j, fixed: base.offset + base.length };
}

// --patch-args '...': more encode options for the patch variants (e.g. '--max-patch-faces 0').
const patchArgs = flag('--patch-args', '').split(' ').filter(Boolean);
// --roi-args '...': encode options of the horse's extra ROI bundles for Fig. 10 (patches cut
// to compact pieces: a region of interest then takes little besides itself; '' for none).
const roiArgs = flag('--roi-args', '--max-patch-faces -1').split(' ').filter(Boolean);
const variants = [
  { key: 'global', label: 'global (--segment none)', args: ['--segment', 'none'], color: '#1f5fbf' },
  { key: 'rule1', label: 'local rule 1', args: ['--segment', 'rule1', ...patchArgs], color: '#2e9d3a' },
  { key: 'rule2', label: 'local rule 2', args: ['--segment', 'rule2', ...patchArgs], color: '#c8372d' },
  { key: 'adaptive', label: 'adaptive (rule 1 --adaptive)', args: ['--segment', 'rule1', '--adaptive', ...patchArgs], color: '#8a4fbf' },
];
// Rates from 0.1 b/v up to the longest bundle (each model keeps those below it).
const niceRates = [0.1, 0.2, 0.3, 0.5, 0.75, 1, 1.5, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64];

// ---- meshes: the irregular ones remeshed once, the semi-regular one as it is
const models = await pool(modelNames, async (name) => {
  const original = join(data, `${name}.ply`);
  const info = JSON.parse(await run('info', original, '--json'));
  let sr = original, remesh = null;
  if (!info.subdivision_levels) {
    sr = join(out, `${name}_sr.ply`);
    const text = reuse && existsSync(sr + '.txt') ? readFileSync(sr + '.txt', 'utf8') : (log(`remesh ${name}`), await run('remesh', original, '-o', sr));
    writeFileSync(sr + '.txt', text);
    remesh = text.split('\n').map((l) => l.trim()).filter((l) => /->|base|remeshing error/.test(l));
  }
  return { name, original, sr, remesh, vertices: info.vertices, faces: info.faces, diagonal: info.bbox_diagonal,
           bboxMin: info.bbox_min, bboxMax: info.bbox_max };
});

// ---- Table 1
log('Table 1 (segment)');
const table1 = await pool(models, async (m) => {
  const text = await run('segment', m.sr, '-o', join(out, `${m.name}_segments.ply`));
  const row = text.split('\n').find((l) => /%\s+\d+\s+[\d.]+%\s*$/.test(l)).trim().split(/\s+/);
  const [vtx, face, reg1, rough1, reg2, rough2] = row.slice(-6);
  return { name: m.name, vtx, face, reg1, rough1, reg2, rough2, notes: text.split('\n').filter((l) => /rule \d: classified/.test(l)).map((l) => l.trim()) };
});

// ---- encodes: every model, every variant, once at the full rate
log('encode');
const encodeJobs = models.flatMap((m) => variants.map((v) => ({ m, v })));
await pool(encodeJobs, async ({ m, v }) => {
  const bundle = join(out, `${m.name}_${v.key}.pwb`);
  const t0 = Date.now();
  const text = reuse && existsSync(bundle) ? '' : await run('encode', m.sr, '-o', bundle, ...v.args);
  const info = await bundleInfo(bundle);
  (m.bundles ??= {})[v.key] = { path: bundle, info, seconds: (Date.now() - t0) / 1000,
                                 summary: text.split('\n').filter((l) => /patches|bytes/.test(l)).map((l) => l.trim()) };
  log(`  ${m.name} ${v.key}: ${info.file_size} bytes, ${info.patches.length} patches, fixed ${info.fixed}`);
});

// ---- Fig. 7: PSNR against the ORIGINAL input at rates in bits per ORIGINAL vertex
log('Fig. 7');
for (const m of models) {
  const longest = Math.max(...variants.map((v) => m.bundles[v.key].info.file_size));
  const grid = niceRates.filter((r) => (r * m.vertices) / 8 < longest);
  m.grid = grid;
  const points = [];
  for (const v of variants) {
    const b = m.bundles[v.key];
    const full = b.info.file_size;
    const rates = grid.filter((r) => (r * m.vertices) / 8 < full).map((r) => ({ bpv: r, bytes: Math.round((r * m.vertices) / 8) }));
    rates.push({ bpv: (8 * full) / m.vertices, bytes: full, full: true });
    // The first decodable point: header, index and base only.
    rates.push({ bpv: (8 * b.info.fixed) / m.vertices, bytes: b.info.fixed, baseOnly: true });
    for (const r of rates) points.push({ v, ...r });
  }
  // Rates above a stream's length take the whole stream: the grid is compared at equal budgets.
  for (const v of variants) {
    const full = m.bundles[v.key].info.file_size;
    for (const r of grid) if ((r * m.vertices) / 8 >= full) points.push({ v, bpv: r, bytes: full, capped: true });
  }
  m.rd = await pool(points, async (p, i) => {
    if (p.bytes < m.bundles[p.v.key].info.fixed) return { ...p, below: true };
    const mesh = join(out, `${m.name}_rd_${i}.ply`);  // one file per point: points run in parallel
    const d = await decode(m.bundles[p.v.key].path, mesh, ['--bytes', String(p.bytes)]);
    const e = await metric(m.original, mesh, ['--samples', String(samples)]);
    unlinkSync(mesh);
    return { ...p, used: d.bytes, ...e };
  });
  // The rules' rates again at equal stream bytes: global decoded with N less the rule's
  // extra header and index bytes, so that what is left of the gap is coding, not index.
  const equal = [];
  for (const key of ['rule1', 'rule2']) {
    const b = m.bundles[key].info;
    const extra = b.fixed - m.bundles.global.info.fixed;
    for (const r of grid) {
      const bytes = Math.round((r * m.vertices) / 8);
      if (r > 0.5 && bytes >= b.fixed && bytes < b.file_size) equal.push({ key, bpv: r, bytes: bytes - extra, extra });
    }
  }
  m.equal = await pool(equal, async (p, i) => {
    const mesh = join(out, `${m.name}_eq_${i}.ply`);
    await decode(m.bundles.global.path, mesh, ['--bytes', String(p.bytes)]);
    const e = await metric(m.original, mesh, ['--samples', String(samples)]);
    unlinkSync(mesh);
    return { ...p, ...e };
  });
  log(`  ${m.name} done`);
}

// ---- Fig. 8 (horse): global synthesis vs subdivision on smooth patches + details on rough ones
const horse = models.find((m) => m.name === 'horse');
let fig8 = null;
let fig10 = null;
if (horse) {
  log('Fig. 8');
  fig8 = [];
  const mesh = join(out, 'horse_fig8.ply');
  const row = async (label, bundleKey, opts, cmd) => {
    const d = await decode(horse.bundles[bundleKey].path, mesh, opts);
    const e = await metric(horse.original, mesh, ['--samples', String(samples)]);
    fig8.push({ label, cmd, bytes: d.bytes, ...e });
  };
  await row('global synthesis, whole stream', 'global', [], `decode horse_global.pwb`);
  for (const rule of ['rule1', 'rule2']) {
    const info = horse.bundles[rule].info;
    const rough = info.patches.map((p, i) => (p.cluster > 0 ? i : -1)).filter((i) => i >= 0);
    if (!rough.length) continue;
    const roi = rough.join(',');
    await row(`${rule}: every patch, whole streams`, rule, [], `decode horse_${rule}.pwb`);
    await row(`${rule}: rough patches whole, smooth subdivided (no details)`, rule, ['--roi', roi, '--others', 'subdiv'],
              `decode horse_${rule}.pwb --roi ${roi} --others subdiv`);
    await row(`${rule}: rough patches whole, smooth as the base`, rule, ['--roi', roi, '--others', 'base'],
              `decode horse_${rule}.pwb --roi ${roi} --others base`);
  }
  // The global bundle cut to the byte count of the subdivision-only reconstruction.
  const sub = fig8.filter((r) => /rough.*subdivided/.test(r.label)).sort((a, b) => a.bytes - b.bytes)[0];
  if (sub) await row(`global synthesis cut to the same bytes (${sub.bytes})`, 'global', ['--bytes', String(sub.bytes)],
                     `decode horse_global.pwb --bytes ${sub.bytes}`);

  // ---- Fig. 10: the head. Longest bbox axis = nose to tail; height = second-longest axis
  // (the legs). The head is the end whose last 15% slab spans less height: the tail hangs
  // down along the legs, the head is carried high and compact.
  log('Fig. 10');
  const lo = horse.bboxMin, hi = horse.bboxMax;
  const ext = [0, 1, 2].map((i) => hi[i] - lo[i]);
  const axes = [0, 1, 2].sort((a, b) => ext[b] - ext[a]);
  const [along, up] = axes;
  const slab = 0.15 * ext[along];
  const regionOf = (end) => {
    const min = [...lo], max = [...hi];
    if (end > 0) min[along] = hi[along] - slab; else max[along] = lo[along] + slab;
    return { min, max };
  };
  // Heights of the original's vertices in each end slab, by a region metric of the mesh on itself:
  // the slab's bbox comes from the patches' boxes is too coarse, so measure the slab through
  // the original mesh's vertices converted to OBJ text.
  const obj = join(out, 'horse_original.obj');
  await run('convert', horse.original, '-o', obj);
  const verts = readFileSync(obj, 'utf8').split('\n').filter((l) => l.startsWith('v ')).map((l) => l.split(/\s+/).slice(1, 4).map(Number));
  const heightSpan = (end) => {
    const r = regionOf(end);
    let a = Infinity, b = -Infinity;
    const box = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
    for (const p of verts) {
      if (p[along] < r.min[along] || p[along] > r.max[along]) continue;
      a = Math.min(a, p[up]); b = Math.max(b, p[up]);
      for (let k = 0; k < 3; ++k) { box[k] = Math.min(box[k], p[k]); box[3 + k] = Math.max(box[3 + k], p[k]); }
    }
    return { span: b - a, box };
  };
  const ends = [-1, 1].map((e) => ({ end: e, ...heightSpan(e) }));
  const head = ends[0].span < ends[1].span ? ends[0] : ends[1];
  const margin = 0.005 * horse.diagonal;
  const box = head.box.map((x, k) => (k < 3 ? x - margin : x + margin));
  const region = box.map((x) => x.toPrecision(8)).join(',');
  const axisName = 'xyz';
  fig10 = { along: axisName[along], up: axisName[up], end: head.end, spans: ends.map((e) => e.span), region, rows: [] };
  // The head's coding error: against the coded semi-regular mesh, as the paper (whose input is
  // semi-regular). Against the original the remeshing error is a floor that every decoding
  // reaches near the base rate (the whole streams' head Hausdorff is the remesh's), which
  // makes the comparison empty; it is reported beside.
  const headMetric = async (mesh) => metric(horse.sr, mesh, ['--region', region]);
  const headVsOriginal = async (mesh) => metric(horse.original, mesh, ['--region', region]);
  const intersects = (p) => [0, 1, 2].every((k) => p.bbox_min[k] <= box[3 + k] && p.bbox_max[k] >= box[k]);
  const centred = (p) => [0, 1, 2].every((k) => { const c = (p.bbox_min[k] + p.bbox_max[k]) / 2; return c >= box[k] && c <= box[3 + k]; });

  // Bisections run in parallel (the job pool), each with its own files; the best decoding
  // found is kept (renamed) for its error against the original.
  const bisect = async (label, bundle, lowBytes, highBytes, optsOf, target, name) => {
    const mesh = join(out, `horse_fig10_${name}.ply`), best = join(out, `horse_fig10_${name}_best.ply`);
    const at = async (n) => {
      const d = await decode(bundle, mesh, optsOf(n));
      return { bytes: d.bytes, ...(await headMetric(mesh)) };
    };
    let hiPt = await at(highBytes);
    if (hiPt.hausdorff > target) {
      unlinkSync(mesh);
      return { label, reached: false, best: hiPt };
    }
    renameSync(mesh, best);
    let a = lowBytes, b = highBytes;
    for (let it = 0; it < 14 && b - a > Math.max(16, 0.005 * b); ++it) {
      const mid = Math.round((a + b) / 2);
      const p = await at(mid);
      if (p.hausdorff <= target) {
        b = mid;
        hiPt = p;
        renameSync(mesh, best);
      } else {
        a = mid;
      }
    }
    const original = await headVsOriginal(best);
    for (const f of [mesh, best]) if (existsSync(f)) unlinkSync(f);
    return { label, reached: true, ...hiPt, original };
  };

  // The decodings compared: global, and per rule the ROI of the patches whose bbox meets the
  // head region (covers it) or whose bbox centre lies in it (tighter, may leave some of the head coarse).
  const g = horse.bundles.global;
  const setups = [{ label: 'global (--bytes N)', key: 'global', covers: true, optsOf: (n) => ['--bytes', String(n)], cmd: 'decode horse_global.pwb --bytes N' }];
  // The ROI bundles: each rule encoded again with --roi-args (as a server holding meshes for
  // region-of-interest viewing would), under keys rule1_roi and rule2_roi.
  const ruleKeys = ['rule1', 'rule2'];
  if (roiArgs.length) {
    for (const rule of ['rule1', 'rule2']) {
      const key = `${rule}_roi`, path = join(out, `horse_${key}.pwb`);
      if (!(reuse && existsSync(path))) await run('encode', horse.sr, '-o', path, '--segment', rule, ...patchArgs, ...roiArgs);
      horse.bundles[key] = { path, info: await bundleInfo(path) };
      ruleKeys.push(key);
    }
  }
  for (const key of ruleKeys) {
    const b = horse.bundles[key];
    const tests = key.endsWith('_roi') ? [['bbox meets the head', intersects]]
                                       : [['bbox meets the head', intersects], ['bbox centre in the head', centred]];
    for (const [how, test] of tests) {
      const patches = b.info.patches.map((p, i) => (test(p) ? i : -1)).filter((i) => i >= 0);
      if (!patches.length) continue;
      const roi = patches.join(',');
      const name = key.endsWith('_roi') ? `${key.slice(0, 5)} encoded with ${roiArgs.join(' ')}` : key;
      setups.push({ label: `ROI ${name}, ${how}`, key, patches, covers: test === intersects, patchCount: b.info.patches.length,
                    optsOf: (n) => ['--roi', roi, '--others', 'base', '--bytes', String(n)],
                    cmd: `decode horse_${key}.pwb --roi ${roi} --others base --bytes N` });
    }
  }
  // The targets: the head's Hausdorff error of the global synthesis at 1, 2 and 4 b/v.
  const mesh10 = join(out, 'horse_fig10.ply');
  fig10.targets = [];
  for (const bpv of [1, 2, 4]) {
    const targetBytes = Math.min(g.info.file_size, Math.round((bpv * horse.vertices) / 8));
    await decode(g.path, mesh10, ['--bytes', String(targetBytes)]);
    const target = (await headMetric(mesh10)).hausdorff;
    const t = { bpv, targetBytes, target, rows: [] };
    t.rows = await pool(setups, async (st, i) => {
      const b = horse.bundles[st.key];
      return { ...(await bisect(st.label, b.path, b.info.fixed, b.info.file_size, st.optsOf, target, `${bpv}_${i}`)),
               cmd: st.cmd, patches: st.patches, patchCount: st.patchCount };
    });
    fig10.targets.push(t);
  }
}

// ---- SVG
function rdSvg(m) {
  const W = 560, H = 360, L = 60, R = 170, T = 20, B = 45;
  const pts = m.rd.filter((p) => !p.below && Number.isFinite(p.psnr));
  const xs = pts.map((p) => Math.log10(p.bpv)), ys = pts.map((p) => p.psnr);
  const x0 = Math.log10(0.1), x1 = Math.max(...xs) + 0.02;
  const y0 = Math.floor(Math.min(...ys) / 5) * 5, y1 = Math.ceil(Math.max(...ys) / 5) * 5;
  const X = (x) => L + ((x - x0) / (x1 - x0)) * (W - L - R), Y = (y) => H - B - ((y - y0) / (y1 - y0)) * (H - T - B);
  let s = `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" font-family="sans-serif" font-size="11">\n`;
  s += `<rect width="${W}" height="${H}" fill="white"/>\n`;
  for (const t of [0.1, 0.2, 0.5, 1, 2, 5, 10].filter((t) => Math.log10(t) <= x1)) {
    s += `<line x1="${X(Math.log10(t))}" y1="${T}" x2="${X(Math.log10(t))}" y2="${H - B}" stroke="#ddd"/>`;
    s += `<text x="${X(Math.log10(t))}" y="${H - B + 14}" text-anchor="middle">${t}</text>\n`;
  }
  for (let y = y0; y <= y1; y += 5) {
    s += `<line x1="${L}" y1="${Y(y)}" x2="${W - R}" y2="${Y(y)}" stroke="#ddd"/><text x="${L - 5}" y="${Y(y) + 4}" text-anchor="end">${y}</text>\n`;
  }
  s += `<rect x="${L}" y="${T}" width="${W - L - R}" height="${H - T - B}" fill="none" stroke="#444"/>\n`;
  s += `<text x="${(L + W - R) / 2}" y="${H - 10}" text-anchor="middle">bits per original vertex (log scale)</text>\n`;
  s += `<text x="14" y="${(T + H - B) / 2}" transform="rotate(-90 14 ${(T + H - B) / 2})" text-anchor="middle">PSNR (dB)</text>\n`;
  variants.forEach((v, k) => {
    const line = pts.filter((p) => p.v.key === v.key && !p.capped).sort((a, b) => a.bpv - b.bpv);
    s += `<polyline fill="none" stroke="${v.color}" stroke-width="1.6" points="${line.map((p) => `${X(Math.log10(p.bpv)).toFixed(1)},${Y(p.psnr).toFixed(1)}`).join(' ')}"/>\n`;
    for (const p of line) s += `<circle cx="${X(Math.log10(p.bpv)).toFixed(1)}" cy="${Y(p.psnr).toFixed(1)}" r="2.5" fill="${v.color}"/>`;
    s += `\n<line x1="${W - R + 10}" y1="${T + 12 + 16 * k}" x2="${W - R + 30}" y2="${T + 12 + 16 * k}" stroke="${v.color}" stroke-width="2"/>`;
    s += `<text x="${W - R + 34}" y="${T + 16 + 16 * k}">${v.label.replace(/ \(.*/, '')}</text>\n`;
  });
  s += `<text x="${L + 4}" y="${T + 12}">${m.name}</text>\n</svg>\n`;
  return s;
}

// ---- report
const f = (x, d = 2) => (x === undefined || x === null || Number.isNaN(x) ? '—' : Number(x).toFixed(d));
const e4 = (x, diag) => (x / diag * 1e4).toFixed(2);
let md = `# Patchwave experiments (issue 5: the paper's Fig. 7, 8, 10 and Table 1)\n\n`;
md += `Generated by \`bash tests/experiments/run ${rel(out)}\` with \`${rel(bin)}\`; meshes from DATA = the shared data folder. `;
md += `Metric: \`patchwave metric ORIGINAL DECODED --json --samples ${samples}\` (symmetric RMS and Hausdorff, PSNR = 20 log10(diag/RMS), diag of the ORIGINAL input). `;
md += `Rates are bits per ORIGINAL input vertex (8 x bytes / input vertices); a decode with N bytes spends N bytes of the bundle (header, index, base, streams) in the encoder's order.\n\n`;

md += `## Meshes\n\n| mesh | input vertices | input faces | semi-regular mesh | remeshing |\n|---|---:|---:|---|---|\n`;
for (const m of models) md += `| ${m.name} | ${m.vertices} | ${m.faces} | ${m.remesh ? `\`patchwave remesh DATA/${m.name}.ply -o ${m.name}_sr.ply\`` : 'the input itself'} | ${m.remesh ? m.remesh.join('; ') : '—'} |\n`;

md += `\n## Table 1: segmentation (\`patchwave segment SR -o OUT.ply\`)\n\n| mesh | # vtx | # face | # reg. 1 | % rough | # reg. 2 | % rough |\n|---|---:|---:|---:|---:|---:|---:|\n`;
for (const t of table1) md += `| ${t.name} | ${t.vtx} | ${t.face} | ${t.reg1} | ${t.rough1} | ${t.reg2} | ${t.rough2} |\n`;
md += `\n${table1.map((t) => `- ${t.name}: ${t.notes.join('; ')}`).join('\n')}\n`;

md += `\n## Bundles (\`patchwave encode SR -o X.pwb --segment none|rule1|rule2 [--adaptive]\`, full rate)\n\n`;
md += `| mesh | variant | bytes | b/v | patches | seams | header+index+base bytes | encode s |\n|---|---|---:|---:|---:|---:|---:|---:|\n`;
for (const m of models) for (const v of variants) {
  const b = m.bundles[v.key];
  md += `| ${m.name} | ${v.key} | ${b.info.file_size} | ${f((8 * b.info.file_size) / m.vertices, 3)} | ${b.info.patches.length} | ${b.info.seams.length} | ${b.info.fixed} | ${f(b.seconds, 1)} |\n`;
}

md += `\n## Fig. 7: rate-distortion, global vs local (same Butterfly filter) and the adaptive chain\n\n`;
md += `Command per point: \`patchwave decode X.pwb -o Y.ply --bytes N\`, then the metric against the original. `;
md += `"—": N is below the bundle's header+index+base, nothing decodes. A rate above a bundle's length is that bundle whole (marked *). `;
md += `Targets: local within 1 dB of global above 0.5 b/v; adaptive >= global.\n\n`;
const verdicts = [];
// A variant's decoding at a grid rate (not its whole-bundle or base-only point).
const rdAt = (m, key, bpv) => m.rd.find((p) => p.v.key === key && p.bpv === bpv && !p.full && !p.baseOnly);
// Each rule's gap at equal stream bytes, per rate (NaN where the rule decodes nothing).
const equalGaps = (m, key) => m.equal.filter((e) => e.key === key).map((e) => {
  const p = rdAt(m, key, e.bpv);
  return { bpv: e.bpv, gap: p && !p.below ? p.psnr - e.psnr : NaN };
});
for (const m of models) {
  writeFileSync(join(out, `fig7_${m.name}.svg`), rdSvg(m));
  md += `### ${m.name}\n\n![Fig. 7 ${m.name}](fig7_${m.name}.svg)\n\n`;
  md += `| b/v | bytes | ${variants.map((v) => `PSNR ${v.key}`).join(' | ')} | rule1 − global | rule2 − global | adaptive − global |\n|---:|---:|${variants.map(() => '---:').join('|')}|---:|---:|---:|\n`;
  const at = (key, bpv) => rdAt(m, key, bpv);
  for (const r of m.grid) {
    const row = variants.map((v) => at(v.key, r));
    if (row.every((p) => !p)) continue;
    const cell = (p) => (!p ? '' : p.below ? '—' : `${f(p.psnr)}${p.capped ? '*' : ''}`);
    const gap = (p) => (!p || !row[0] || p.below || row[0].below ? (p && p.below && row[0] && !row[0].below ? 'no decode' : '—') : f(p.psnr - row[0].psnr));
    md += `| ${r} | ${Math.round((r * m.vertices) / 8)} | ${row.map(cell).join(' | ')} | ${gap(row[1])} | ${gap(row[2])} | ${gap(row[3])} |\n`;
    if (r > 0.5 && row[0] && !row[0].below) {
      for (const [k, p] of [[1, row[1]], [2, row[2]], [3, row[3]]]) {
        if (!p) continue;
        const g = p.below ? -Infinity : p.psnr - row[0].psnr;
        verdicts.push({ m: m.name, key: variants[k].key, bpv: r, gap: g });
      }
    }
  }
  const eqRates = [...new Set(m.equal.map((p) => p.bpv))];
  if (eqRates.length) {
    const extra = (key) => m.equal.find((p) => p.key === key)?.extra;
    md += `\nAt equal stream bytes (global decoded with N less the rule's extra header and index bytes: rule1 ${extra('rule1') ?? '—'} B, rule2 ${extra('rule2') ?? '—'} B), what is left of the gap is coding:\n\n`;
    md += `| b/v | rule1 − global, equal stream bytes | rule2 − global, equal stream bytes |\n|---:|---:|---:|\n`;
    const gaps = { rule1: equalGaps(m, 'rule1'), rule2: equalGaps(m, 'rule2') };
    for (const r of eqRates) {
      const cell = (key) => {
        const g = gaps[key].find((x) => x.bpv === r);
        return g && Number.isFinite(g.gap) ? f(g.gap) : '—';
      };
      md += `| ${r} | ${cell('rule1')} | ${cell('rule2')} |\n`;
    }
  }
  md += `\nBase only (header+index+base): ${variants.map((v) => { const p = m.rd.find((q) => q.v.key === v.key && q.baseOnly); return `${v.key} ${f(p.bpv, 3)} b/v ${f(p.psnr)} dB`; }).join('; ')}.\n`;
  md += `Whole streams: ${variants.map((v) => { const p = m.rd.find((q) => q.v.key === v.key && q.full); return `${v.key} ${f(p.bpv, 3)} b/v ${f(p.psnr)} dB`; }).join('; ')}.\n\n`;
}
const check = (key, ok) => {
  const vs = verdicts.filter((x) => x.key === key);
  const bad = vs.filter((x) => !ok(x.gap));
  const worst = vs.reduce((a, x) => Math.min(a, x.gap), Infinity);
  return `${bad.length ? 'NOT MET' : 'met'} (${vs.length - bad.length} of ${vs.length} rates above 0.5 b/v; worst gap ${Number.isFinite(worst) ? f(worst) + ' dB' : 'no decode'}${bad.length ? '; fails at ' + bad.map((x) => `${x.m} ${x.bpv}`).join(', ') : ''})`;
};
md += `**Targets.** rule1 within 1 dB of global: ${check('rule1', (g) => g >= -1)}. rule2 within 1 dB: ${check('rule2', (g) => g >= -1)}. adaptive >= global: ${check('adaptive', (g) => g >= 0)}.\n\n`;
// The paper states its loss as an average ("3 or 4 dB in average ... for a bitrate greater
// than 0.5 b/v"): the gap averaged over log rate (trapezoids between the rates above 0.5
// b/v, as a Bjontegaard delta averages PSNR), with and without the index's extra bytes.
// The issue's own measure takes 0.5 to 4 b/v (ISSUE_RANGE); a rate there where the rule
// decodes nothing while global does (its header, index and base exceed the rate) cannot
// be averaged away: that mesh fails, and the report names the rate.
const ISSUE_RANGE = [0.5, 4];
const meanGap = (points, range = null) => {
  const inRange = range ? points.filter((x) => x.bpv >= range[0] && x.bpv <= range[1]) : points;
  const missing = inRange.filter((x) => x.gap === -Infinity);
  if (range && missing.length) return { gap: -Infinity, missing: missing.map((x) => x.bpv) };
  const ps = inRange.filter((x) => Number.isFinite(x.gap)).sort((a, b) => a.bpv - b.bpv);
  if (ps.length < 2) return null;
  let area = 0;
  for (let i = 1; i < ps.length; ++i) area += ((ps[i].gap + ps[i - 1].gap) / 2) * Math.log(ps[i].bpv / ps[i - 1].bpv);
  return { gap: area / Math.log(ps[ps.length - 1].bpv / ps[0].bpv), from: ps[0].bpv, to: ps[ps.length - 1].bpv };
};
md += `Averaged over log rate (the paper's measure of its 3-4 dB: the gap integrated over log b/v between the rates above 0.5 b/v, divided by the log range), in dB:\n\n`;
md += `| mesh | rates | rule1 − global | rule2 − global | rule1, equal stream bytes | rule2, equal stream bytes | rule1, ${ISSUE_RANGE[0]}–${ISSUE_RANGE[1]} b/v | rule2, ${ISSUE_RANGE[0]}–${ISSUE_RANGE[1]} b/v |\n|---|---|---:|---:|---:|---:|---:|---:|\n`;
const averaged = { rule1: [], rule2: [] }, issueAveraged = { rule1: [], rule2: [] };
const cell = (a) => (!a ? '—' : a.missing ? `no decode at ${a.missing.join(', ')} b/v` : f(a.gap));
for (const m of models) {
  const whole = {}, coding = {}, issue = {};
  for (const key of ['rule1', 'rule2']) {
    const points = verdicts.filter((x) => x.m === m.name && x.key === key);
    whole[key] = meanGap(points);
    coding[key] = meanGap(equalGaps(m, key));
    issue[key] = meanGap(points, ISSUE_RANGE);
    if (whole[key]) averaged[key].push({ m: m.name, gap: whole[key].gap, text: cell(whole[key]) });
    if (issue[key]) issueAveraged[key].push({ m: m.name, gap: issue[key].gap, text: cell(issue[key]) });
  }
  const range = whole.rule1 ?? whole.rule2;
  md += `| ${m.name} | ${range ? `${range.from}–${range.to} b/v` : '—'} | ${cell(whole.rule1)} | ${cell(whole.rule2)} | ${cell(coding.rule1)} | ${cell(coding.rule2)} | ${cell(issue.rule1)} | ${cell(issue.rule2)} |\n`;
}
const averageVerdict = (list) => {
  const bad = list.filter((x) => x.gap < -1);
  return `${list.length - bad.length} of ${list.length} meshes${bad.length ? ` (not ${bad.map((x) => `${x.m} ${x.text}`).join(', ')})` : ''}`;
};
md += `\nAveraged over every rate above 0.5 b/v, local is within 1 dB of global: rule1 on ${averageVerdict(averaged.rule1)}, rule2 on ${averageVerdict(averaged.rule2)}. `;
md += `Over ${ISSUE_RANGE[0]}–${ISSUE_RANGE[1]} b/v, the range issue 20's target names: rule1 on ${averageVerdict(issueAveraged.rule1)}, rule2 on ${averageVerdict(issueAveraged.rule2)}.\n\n`;
md += `The adaptive chain merges neighbours that chose the same filter: its bundles hold ${models.map((m) => `${m.name} ${m.bundles.adaptive.info.patches.length}`).join(', ')} patch(es), filters ${models.map((m) => `${m.name} ${[...new Set(m.bundles.adaptive.info.patches.map((p) => p.filter))].join('+')}`).join(', ')}. One patch is the global chain with that filter: adaptive >= global then says that no patch coded in fewer bytes with the other filter, not that patches beat global.\n\n`;

if (fig8) {
  md += `## Fig. 8 (horse): global synthesis vs subdivision on smooth patches and details on rough ones\n\n`;
  md += `Rough patches: cluster 1 in \`patchwave info X.pwb --json\`. Errors against the original horse; ×1e-4 = in units of 1e-4 of the bbox diagonal.\n\n`;
  md += `| reconstruction | command | bytes | RMS (L2) | L2 ×1e-4 diag | Hausdorff | Hausdorff ×1e-4 diag | PSNR |\n|---|---|---:|---:|---:|---:|---:|---:|\n`;
  for (const r of fig8) md += `| ${r.label} | \`${r.cmd}\` | ${r.bytes} | ${r.rms.toExponential(3)} | ${e4(r.rms, r.diagonal)} | ${r.hausdorff.toExponential(3)} | ${e4(r.hausdorff, r.diagonal)} | ${f(r.psnr)} |\n`;
  md += '\n';
}
if (fig10) {
  md += `## Fig. 10 (horse): bytes for the same local Hausdorff error on the head, global vs ROI\n\n`;
  md += `Head: the longest bbox axis (${fig10.along}) runs nose to tail, the height is the second-longest (${fig10.up}, the legs); of the two end slabs of 15% of the length, the head's spans less height (${fig10.spans.map((s) => s.toFixed(4)).join(' vs ')}: the tail hangs down, the head does not), here the ${fig10.end > 0 ? '+' : '−'}${fig10.along} end. `;
  md += `Head region = the bbox of the original's vertices in that slab, widened by 0.5% of the diagonal: \`--region ${fig10.region}\`. `;
  md += `ROI patches: those whose bbox (bundle index) meets the region, or whose bbox centre lies in it. ${roiArgs.length ? `The ROI bundles (\`horse_rule1_roi.pwb\`, \`horse_rule2_roi.pwb\`) are the rules' bundles encoded again with \`${roiArgs.join(' ')}\` (\`encode SR -o X.pwb --segment RULE ${roiArgs.join(' ')}\`): large patches cut into compact pieces, so that the head's patches hold little else; their Fig. 7 cost is not in the table above (more streams, a larger index). ` : ''}Local error: \`patchwave metric SR Y.ply --region ...\` (samples of either surface inside the box, both directions) against the coded semi-regular mesh SR (coding error, as in the paper, whose input is semi-regular); against the original the remeshing error (its Hausdorff is in the Meshes table) is a floor that every decoding reaches near its base rate. `;
  md += `Target: the head Hausdorff of the global synthesis at 1, 2 and 4 b/v. Bytes by bisection (the least N found with head Hausdorff <= target), each decode spending N bytes in all (header, index, base, streams). Target of the issue: >= 60% fewer bytes with ROI.\n\n`;
  const best = [];  // per head target: its best ROI saving (the issue asks 60 % at each)
  for (const t of fig10.targets) {
    const savings = [];
    md += `### Same head error as global at ${t.bpv} b/v (${t.targetBytes} bytes): head Hausdorff ${t.target.toExponential(3)}\n\n`;
    md += `| decoding | command | ROI patches | bytes | head Hausdorff | head RMS | saving vs global | head Hausdorff vs original |\n|---|---|---|---:|---:|---:|---:|---:|\n`;
    const g = t.rows[0];
    for (const r of t.rows) {
      const p = r.reached ? r : r.best;
      const saving = r.reached && g.reached ? `${f(100 * (1 - r.bytes / g.bytes), 1)}%` : 'target not reached';
      if (r !== g && r.reached && g.reached) savings.push(100 * (1 - r.bytes / g.bytes));
      md += `| ${r.label} | \`${r.cmd}\` | ${r.patches ? `${r.patches.length} of ${r.patchCount}: ${r.patches.join(',')}` : '—'} | ${p.bytes}${r.reached ? '' : ' (all)'} | ${p.hausdorff.toExponential(3)} | ${p.rms.toExponential(3)} | ${r === g ? '—' : saving} | ${r.original ? r.original.hausdorff.toExponential(3) : '—'} |\n`;
    }
    md += '\n';
    best.push({ bpv: t.bpv, saving: savings.length ? Math.max(...savings) : null });
  }
  const met = best.length && best.every((b) => b.saving !== null && b.saving >= 60);
  md += `**Target** (>= 60% fewer bytes at every head target): ${met ? 'met' : 'NOT MET'} (best saving ${best.map((b) => `${b.bpv} b/v ${b.saving === null ? 'none' : f(b.saving, 1) + '%'}`).join(', ')}).\n\n`;
}
md += `Run time: ${((Date.now() - started) / 1000).toFixed(0)} s (jobs ${jobs}).\n`;
writeFileSync(join(out, 'report.md'), md);
writeFileSync(join(out, 'report.json'), JSON.stringify({ table1, models: models.map((m) => ({ ...m, rd: m.rd.map(({ v, ...p }) => ({ variant: v.key, ...p })) })), fig8, fig10 }, null, 1));
log(`wrote ${join(out, 'report.md')}`);
