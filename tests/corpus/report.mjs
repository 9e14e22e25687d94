// The wild-corpus benchmark: every mesh of 20 KB or more of Debian's libcgal-demo encoded
// with the defaults (`patchwave encode MESH -o MESH.pwb`), its whole stream and prefixes
// measured against the original, against Draco at qp 6..16; OUT/report.md, OUT/ratios.svg
// and OUT/report.json. Run by tests/corpus/run (which fetches the corpus); see README.md here.
//   node tests/corpus/report.mjs --meshes DIR [OUT] [--jobs N] [--reuse] [--limit N]
//        [--only NAME,...] [--points N] [--samples N]
// PATCHWAVE_BIN (default build/bin/patchwave).
import { spawnSync } from 'node:child_process';
import { mkdirSync, readdirSync, statSync, writeFileSync } from 'node:fs';
import { basename, dirname, join, relative, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { allowedRefusal, analyseMesh, exactPsnr, levels, targets } from './analyse.mjs';
import { dracoHighQps, dracoQps, knownChunkKinds, measureMesh, which } from './measure.mjs';
import { ratioSvg } from './plot.mjs';

const repo = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const flag = (name, fallback) => {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  const v = args[i + 1];
  args.splice(i, 2);
  return v;
};
const switchFlag = (name) => (args.includes(name) ? (args.splice(args.indexOf(name), 1), true) : false);
const meshDir = resolve(flag('--meshes', join(repo, 'build/corpus/data/meshes')));
const jobs = Number(flag('--jobs', '2'));
const limit = Number(flag('--limit', '0'));
const only = flag('--only', '');
const points = Number(flag('--points', '12'));  // prefixes decoded per bundle, log-spaced
const samples = flag('--samples', '');          // metric's samples per side; default 10 x max faces
const reuse = switchFlag('--reuse');
if (args.some((a) => a.startsWith('--'))) throw new Error(`unknown option ${args.find((a) => a.startsWith('--'))}`);
const out = resolve(args[0] ?? join(repo, 'build/corpus/report'));
const bin = resolve(process.env.PATCHWAVE_BIN ?? join(repo, 'build/bin/patchwave'));
const minBytes = 20 * 1024;
const started = Date.now();
const log = (...m) => console.log(`[${((Date.now() - started) / 1000).toFixed(0)} s]`, ...m);
const rel = (p) => relative(repo, p) || '.';

// Debian's draco package version, for the report.
function dracoVersion() {
  const r = spawnSync('dpkg-query', ['-W', '-f=${Version}', 'draco'], { encoding: 'utf8' });
  return r.status === 0 ? `Debian draco ${r.stdout.trim()}` : 'draco_encoder (version unknown)';
}

function context() {
  const encoder = which('draco_encoder'), decoder = which('draco_decoder');
  if (!encoder || !decoder) throw new Error('no draco_encoder / draco_decoder (apt package draco; tests/corpus/run installs it)');
  statSync(bin);  // throws when the tool is not built
  const work = join(out, 'work'), cacheDir = join(out, 'cache');
  mkdirSync(work, { recursive: true });
  mkdirSync(cacheDir, { recursive: true });
  return {
    bin, binKey: String(statSync(bin).mtimeMs), work, cacheDir, reuse, points,
    draco: { encoder, decoder, key: `${statSync(encoder).mtimeMs}:${statSync(decoder).mtimeMs}`, version: dracoVersion() },
    metricArgs: samples ? ['--samples', samples] : [],
  };
}

// Every file of the corpus folder of at least 20 KB, by name; --only and --limit choose.
function corpusFiles() {
  let files = readdirSync(meshDir).filter((f) => statSync(join(meshDir, f)).isFile() && statSync(join(meshDir, f)).size >= minBytes).sort();
  if (only) {
    const wanted = only.split(',');
    const unknown = wanted.filter((w) => !files.some((f) => f === w || f.replace(/\.[^.]*$/, '') === w));
    if (unknown.length) throw new Error(`--only: no mesh ${unknown.join(', ')} of 20 KB or more in ${meshDir}`);
    files = files.filter((f) => wanted.includes(f) || wanted.includes(f.replace(/\.[^.]*$/, '')));
  }
  return (limit > 0 ? files.slice(0, limit) : files).map((f) => join(meshDir, f));
}

// Runs fn over items, `jobs` at a time; the largest files first, so that no large one is
// left alone at the end.
async function pool(items, fn) {
  const order = items.map((f, i) => ({ f, i, size: statSync(f).size })).sort((a, b) => b.size - a.size);
  const results = new Array(items.length);
  let next = 0;
  const worker = async () => {
    while (next < order.length) {
      const { f, i } = order[next++];
      results[i] = await fn(f);
    }
  };
  await Promise.all(Array.from({ length: Math.min(jobs, items.length) }, worker));
  return results;
}

// ---- formatting
const fix = (x, d = 1) => (x === null || x === undefined || Number.isNaN(x) ? '—' : x === Infinity ? 'exact' : Number(x).toFixed(d));
const pct = (n, d) => (d ? `${((100 * n) / d).toFixed(0)} %` : '—');
function oursCell(e) {
  if (!e) return '—';
  if (e.kind === 'not reached') return 'not reached';
  return e.kind === 'first' ? `${Math.round(e.bytes)} (base)` : String(Math.round(e.bytes));
}
function dracoCell(e) {
  if (!e) return '—';
  if (e.kind === 'first') return `below qp ${e.at.qp} (≤ ${e.bytes})`;
  if (e.kind === 'not reached') return `above qp ${e.at.qp} (> ${e.bytes})`;
  return String(Math.round(e.bytes));
}
const ratioCell = (r) => (!r ? '—' : `${r.bound === '>=' ? '≥ ' : r.bound === '<=' ? '≤ ' : ''}${r.value.toFixed(2)}`);

// What the encoder did, in a few words: refused, repaired, remeshed or taken as it is.
function encodeCell(r) {
  if (!r.encode.ok) return `**refused**: ${r.encode.reason}`;
  const parts = [];
  if (r.encode.repaired.length) parts.push(`repaired: ${r.encode.repaired.join('; ')}`);
  parts.push(r.encode.remeshed ? 'remeshed' : `semi-regular already (${r.bundle?.levels ?? '?'} level${r.bundle?.levels === 1 ? '' : 's'})`);
  if (r.encode.notes.length) parts.push(`note: ${r.encode.notes.join('; ')}`);
  return parts.join('; ');
}

function meshTable(measured, analysed) {
  let md = `| mesh | KB | vertices | faces | encode | remesh PSNR | full PSNR | bundle bytes | ${levels.map((L) => `bytes @${L} dB`).join(' | ')} | `;
  md += `${levels.map((L) => `Draco @${L} dB`).join(' | ')} | Draco @full PSNR | ratio @60 | ratio @70 | ratio @full |\n`;
  md += `|---|---:|---:|---:|---|---:|---:|---:|${levels.map(() => '---:').join('|')}|${levels.map(() => '---:').join('|')}|---:|---:|---:|---:|\n`;
  measured.forEach((r, k) => {
    const a = analysed[k];
    const vf = r.input.error ? `— | — ` : `${r.input.vertices} | ${r.input.faces} `;
    const remeshPsnr = r.bundle?.remesh ? fix(r.bundle.remesh.psnr, 2) : r.encode.ok ? 'not remeshed' : '—';
    md += `| ${r.name} | ${(r.fileBytes / 1024).toFixed(0)} | ${vf}| ${encodeCell(r)} | ${remeshPsnr} | ${a.full ? fix(a.full.psnr, 2) : '—'} | ${a.full ? a.full.bytes : '—'} | `;
    md += `${levels.map((L) => (a.ours ? oursCell(a.ours[L]) : '—')).join(' | ')} | ${levels.map((L) => dracoCell(a.draco[L])).join(' | ')} | `;
    md += `${dracoCell(a.draco.full)} | ${ratioCell(a.ratio?.[60])} | ${ratioCell(a.ratio?.[70])} | ${ratioCell(a.ratio?.full)} |\n`;
  });
  return md;
}

// Refused meshes grouped by the gist of their reason (its first clause; the per-mesh
// table has it whole).
function refusalGroups(refused) {
  const groups = new Map();
  for (const a of refused) {
    let why = a.reason.startsWith(`${a.name}: `) ? a.reason.slice(a.name.length + 2) : a.reason;
    why = why.split(';')[0];
    if (why.length > 80) why = why.split(':')[0];
    if (allowedRefusal(a.reason)) why += ' (point cloud or empty: allowed)';
    groups.set(why, [...(groups.get(why) ?? []), a.name]);
  }
  return [...groups];
}

// The issue's targets one by one: met / not met with the numbers.
function summaryTable(t) {
  const verdict = (ok) => (ok ? 'met' : '**not met**');
  const share = (x) => `${x.met} of ${x.total} (${pct(x.met, x.total)})${x.undetermined ? `, ${x.undetermined} undetermined (a Draco bound: ${x.undeterminedNames.join(', ')})` : ''}`;
  const refusals = refusalGroups(t.refused).map(([why, names]) => `${why}: ${names.join(', ')}`).join('; ');
  let md = `| target | measured | verdict |\n|---|---|---|\n`;
  md += `| refused: point clouds and empty files only | ${t.refused.length} of ${t.rows} refused: ${refusals || 'none'} | ${verdict(!t.badRefusals.length)}${t.badRefusals.length ? ` (${t.badRefusals.length} meshes refused)` : ''} |\n`;
  md += `| full-stream PSNR ≥ 80 dB on ≥ 90 % of the meshes | ${share(t.psnr80)} | ${verdict(t.psnr80.met >= 0.9 * t.psnr80.total)} |\n`;
  md += `| full-stream PSNR ≥ 75 dB on all meshes | ${share(t.psnr75)}${t.psnr75.failing.length ? `; below: ${t.psnr75.failing.join(', ')}` : ''} | ${verdict(t.psnr75.met === t.psnr75.total)} |\n`;
  md += `| at 70 dB, ≤ 0.5 × Draco's bytes on ≥ 80 % of the meshes of ≥ 5,000 vertices | ${share(t.half70)} | ${verdict(t.half70.met >= 0.8 * t.half70.total)} |\n`;
  md += `| at the full stream's PSNR, ≤ 1.05 × Draco's bytes on ≥ 80 % of the meshes | ${share(t.full105)} | ${verdict(t.full105.met >= 0.8 * t.full105.total)} |\n`;
  md += `| median full-stream PSNR (encoded meshes) | ${fix(t.medianPsnr, 2)} dB over ${t.encoded}; ${t.below70} of ${t.encoded} below 70 dB | — |\n`;
  const m = t.medianRatioFull;
  const says = !m ? '' : m > 1 ? `: Draco needs ${fix(m, 2)}× fewer bytes` : `: ${fix(1 / m, 2)}× fewer bytes than Draco`;
  md += `| median ratio at the full stream's PSNR | ${fix(m, 2)} over ${t.ratiosFull} (bounds at their value)${says}; bundles smaller than Draco at their own PSNR: ${t.smaller.met} of ${t.smaller.total} | — |\n`;
  return md;
}

// Everything odd the runs printed or the originals' descriptions show, per mesh.
function notes(measured) {
  const lines = [];
  for (const r of measured) {
    const n = [];
    const i = r.input;
    if (i.error) n.push(`original: ${i.error}`);
    else {
      if (i.non_manifold_edges || i.non_manifold_vertices) n.push(`non-manifold (${i.non_manifold_edges} edges, ${i.non_manifold_vertices} vertices)`);
      if (i.components > 1) n.push(`${i.components} components`);
      if (i.boundary_loops) n.push(`${i.boundary_loops} boundary loop${i.boundary_loops > 1 ? 's' : ''}`);
      if (i.genus > 0) n.push(`genus ${i.genus}`);
      if (i.subdivision_levels) n.push(`detected as semi-regular (${i.subdivision_levels} level${i.subdivision_levels > 1 ? 's' : ''}): encoded as it is, not remeshed`);
      if (i.degenerate_faces || i.unreferenced_vertices) n.push(`${i.degenerate_faces} degenerate faces, ${i.unreferenced_vertices} unreferenced vertices`);
    }
    if (!r.encode.ok && /not a manifold/.test(r.encode.reason) && !i.error && !i.non_manifold_edges && !i.non_manifold_vertices) {
      n.push('`info` finds the original manifold, the encoder (after its repairs) does not');
    }
    if (r.encode.ok && r.encode.topology && !/preserved$/.test(r.encode.topology)) n.push(`remesh topology: ${r.encode.topology}`);
    if (r.encode.warnings?.length) n.push(`encode stderr: ${r.encode.warnings.join(' / ')}`);
    if (r.bundle?.unknownKinds.length) n.push(`chunk kinds beyond ${knownChunkKinds.join('/')}: ${r.bundle.unknownKinds.map((k) => `${k} ×${r.bundle.kinds[k]}`).join(', ')}`);
    if (r.error) n.push(`benchmark step failed: ${r.error}`);
    if (r.full?.error) n.push(`decode failed: ${r.full.error}`);
    const warned = [r.full, ...(r.points ?? [])].filter((p) => p?.warnings?.length);
    if (warned.length) n.push(`decode warnings: ${[...new Set(warned.flatMap((p) => p.warnings))].join(' / ')}`);
    const failedPoints = (r.points ?? []).filter((p) => p.error);
    if (failedPoints.length) n.push(`${failedPoints.length} prefix decodes failed: ${failedPoints[0].error}`);
    const dracoErrors = (r.draco?.rows ?? []).filter((p) => p.error);
    if (dracoErrors.length) n.push(`Draco failed at qp ${dracoErrors.map((p) => p.qp).join(',')}: ${dracoErrors[0].error}`);
    if (n.length) lines.push(`- ${r.name}: ${n.join('; ')}`);
  }
  return lines.join('\n');
}

function report(measured, analysed, t, ctx) {
  const cmd = `bash tests/corpus/run ${rel(out)} --jobs ${jobs}${reuse ? ' --reuse' : ''}${limit ? ` --limit ${limit}` : ''}${only ? ` --only ${only}` : ''}${points !== 12 ? ` --points ${points}` : ''}${samples ? ` --samples ${samples}` : ''}`;
  const deb = readdirSync(dirname(dirname(meshDir))).find((f) => /^libcgal-demo_.*\.deb$/.test(f));
  let md = `# Wild corpus: Debian's libcgal-demo meshes with the default encoder, against Draco\n\n`;
  md += `Generated by \`${cmd}\` with \`${rel(bin)}\`; corpus: ${deb ?? 'libcgal-demo'}, data/meshes/, every file of 20 KB or more (${measured.length} files). `;
  md += `Per mesh: \`patchwave encode MESH -o MESH.pwb\` (no options); the whole bundle decoded (\`patchwave decode MESH.pwb -o X.ply\`) and ${points} prefixes \`decode --bytes N\` at N log-spaced from the header+index+base bytes to the file size; `;
  md += `each measured by \`patchwave metric ORIGINAL X.ply --json${samples ? ` --samples ${samples}` : ''}\` (PSNR = 20 log10(diag / symmetric RMS), ${samples ? `${samples} samples a side` : 'the default 10 × max(faces) samples a side'}). `;
  md += `Draco: \`draco_encoder -i IN -o X.drc -cl 7 -qp Q\` for Q = ${dracoQps[0]}..${dracoQps[dracoQps.length - 1]} (then ${dracoHighQps[0]}.. up to ${dracoHighQps[dracoHighQps.length - 1]} until Draco reaches the full stream's PSNR, where that passes qp ${dracoQps[dracoQps.length - 1]}'s), \`draco_decoder -i X.drc -o X.ply\`, the same metric against the original (IN: the original, or its \`patchwave convert\` to PLY when Draco cannot read the format). `;
  md += `Bytes at a PSNR: on the Pareto front of the measured (bytes, PSNR) points (for ours the bytes a prefix decode used; Draco's bytes are not always monotone in qp), linear interpolation in (log bytes, PSNR) between the two points around it; "(base)": the header, index and base alone reach it; Draco "below qp Q" / "above qp Q": out of its measured range, so a ratio is then a bound (≥ / ≤). PSNRs of ${exactPsnr} dB and more are exact decodes up to rounding ("exact"). `;
  md += `Ratio = ours / Draco's bytes; at the full stream's PSNR ours is the whole file.\n\n`;
  md += `## Targets\n\n${summaryTable(t)}\n`;
  md += `Meshes: the ${t.meshes} files with faces (a refused mesh counts as failing every target); meshes of ≥ 5,000 vertices: ${t.half70.total}, counted on the original (\`patchwave info --json\`).\n\n`;
  md += `## Ratios\n\n![bundle bytes / Draco bytes per mesh](ratios.svg)\n\n`;
  md += `## Per mesh\n\n${meshTable(measured, analysed)}\n`;
  md += `## Notes on the meshes\n\n${notes(measured) || 'none'}\n\n`;
  const encodeSeconds = measured.reduce((s, r) => s + (r.encode.seconds ?? 0), 0);
  md += `Run time: ${((Date.now() - started) / 1000).toFixed(0)} s with --jobs ${jobs}${reuse ? ' (--reuse: steps already done were not run again)' : ''}; the encodes took ${encodeSeconds.toFixed(0)} s in all (when they ran). Draco: ${ctx.draco.version}.\n`;
  return md;
}

const ctx = context();
const files = corpusFiles();
log(`${files.length} meshes of ${minBytes / 1024} KB or more in ${rel(meshDir)}; jobs ${jobs}${reuse ? ', reuse' : ''}`);
const measured = await pool(files, async (f) => {
  const r = await measureMesh(ctx, f);
  const a = analyseMesh(r);
  log(`  ${r.name}: ${r.error ? `failed: ${r.error}` : r.encode.ok ? `${r.bundle.fileSize} B, full ${fix(a.full?.psnr, 2)} dB, ratio @full ${ratioCell(a.ratio?.full)}` : `refused (${r.encode.reason})`} [${r.seconds.toFixed(0)} s]`);
  return r;
});
const analysed = measured.map(analyseMesh);
const t = targets(analysed);
writeFileSync(join(out, 'ratios.svg'), ratioSvg(analysed, `Bundle bytes / Draco bytes per mesh: libcgal-demo, default encode, ${t.ratiosFull} meshes by their ratio at the full stream's PSNR`));
writeFileSync(join(out, 'report.md'), report(measured, analysed, t, ctx));
writeFileSync(join(out, 'report.json'), JSON.stringify({ measured, analysed }, (k, v) => (v === Infinity ? 'inf' : v), 1));
log(`wrote ${rel(join(out, 'report.md'))} and ratios.svg (${basename(out)}/)`);
