// The command-line tool as a user meets it: help, one-line errors, exit codes, JSON.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, writeFileSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { nativeTool } from '../node/support.mjs';

const run = (...args) => spawnSync(nativeTool(), args, { encoding: 'utf8' });
const oneLine = (text) => text.trim().split('\n').length === 1;

// npm's bunny as an OBJ file in `dir`.
function writeBunny(bunny, dir) {
  const path = join(dir, 'bunny.obj');
  writeFileSync(path, bunny.positions.map((p) => `v ${p.join(' ')}`).join('\n') + '\n' +
    bunny.cells.map((c) => `f ${c.map((i) => i + 1).join(' ')}`).join('\n') + '\n');
  return path;
}

// A smooth bumpy ball, an irregular UV sphere of 14,282 vertices (OBJ).
function writeBall(dir) {
  const rings = 120, segments = 120, v = [[0, 0, 1]], f = [];
  for (let r = 1; r < rings; r++) {
    for (let s = 0; s < segments; s++) {
      const th = Math.PI * r / rings, ph = 2 * Math.PI * s / segments, k = 1 + 0.05 * Math.sin(5 * th) * Math.cos(3 * ph);
      v.push([k * Math.sin(th) * Math.cos(ph), k * Math.sin(th) * Math.sin(ph), k * Math.cos(th)]);
    }
  }
  v.push([0, 0, -1]);
  const at = (r, s) => 1 + (r - 1) * segments + (s % segments), south = v.length - 1;
  for (let s = 0; s < segments; s++) f.push([0, at(1, s), at(1, s + 1)], [south, at(rings - 1, s + 1), at(rings - 1, s)]);
  for (let r = 1; r + 1 < rings; r++) {
    for (let s = 0; s < segments; s++) f.push([at(r, s), at(r + 1, s), at(r + 1, s + 1)], [at(r, s), at(r + 1, s + 1), at(r, s + 1)]);
  }
  const path = join(dir, 'ball.obj');
  writeFileSync(path, v.map((p) => `v ${p.join(' ')}`).join('\n') + '\n' + f.map((t) => `f ${t.map((i) => i + 1).join(' ')}`).join('\n') + '\n');
  return path;
}

const octahedron = ['v 1 0 0', 'v -1 0 0', 'v 0 1 0', 'v 0 -1 0', 'v 0 0 1', 'v 0 0 -1',
  'f 1 3 5', 'f 3 2 5', 'f 2 4 5', 'f 4 1 5', 'f 3 1 6', 'f 2 3 6', 'f 4 2 6', 'f 1 4 6'].join('\n') + '\n';

test('--help lists the subcommands', () => {
  const r = run('--help');
  assert.equal(r.status, 0);
  for (const sub of ['info', 'metric', 'subdivide', 'convert', 'noise', 'segment']) assert.match(r.stdout, new RegExp(sub));
});

test('errors are one line, name the file, and exit non-zero', () => {
  const missing = run('info', '/nonexistent/mesh.ply');
  assert.notEqual(missing.status, 0);
  assert.ok(oneLine(missing.stderr), missing.stderr);
  assert.match(missing.stderr, /^patchwave: error: .*mesh\.ply/);

  const unknown = run('frobnicate');
  assert.notEqual(unknown.status, 0);
  assert.ok(oneLine(unknown.stderr), unknown.stderr);

  const noArgs = run('metric', 'a.ply');
  assert.notEqual(noArgs.status, 0);
  assert.ok(oneLine(noArgs.stderr), noArgs.stderr);

  // Numbers past their type's range are refused like any other bad value (they threw).
  for (const [flag, value, what] of [['--roi', '99999999999999999999', /--roi: '9+' is not a patch number/],
    ['--others', '99999999999999999999', /--others: '9+' is not base, subdiv or a byte count/]]) {
    const huge = run('decode', 'any.pwb', '-o', 'out.ply', ...(flag === '--others' ? ['--roi', '0'] : []), flag, value);
    assert.equal(huge.status, 1, huge.stderr);
    assert.ok(oneLine(huge.stderr), huge.stderr);
    assert.match(huge.stderr, what);
  }
});

test('info, subdivide and metric on a generated octahedron', () => {
  const dir = mkdtempSync(join(tmpdir(), 'patchwave-cli-'));
  try {
    const base = join(dir, 'octa.obj');
    writeFileSync(base, octahedron);
    const info = JSON.parse(run('info', '--json', base).stdout);
    assert.equal(info.vertices, 6);
    assert.equal(info.faces, 8);
    assert.equal(info.genus, 0);
    assert.equal(info.subdivision_levels, 0);

    const fine = join(dir, 'octa4.ply');
    assert.equal(run('subdivide', base, '--levels', '4', '-o', fine).status, 0);
    const fineInfo = JSON.parse(run('info', '--json', fine).stdout);
    assert.equal(fineInfo.faces, 8 * 4 ** 4);
    assert.equal(fineInfo.subdivision_levels, 4);
    assert.equal(fineInfo.base_faces, 8);

    // Midpoint subdivision does not move the surface: distance 0 both ways.
    const same = JSON.parse(run('metric', '--json', base, fine).stdout);
    assert.ok(same.rms < 1e-9, `rms ${same.rms}`);

    const noisy = join(dir, 'noisy.ply');
    assert.equal(run('noise', fine, '--amplitude', '0.01', '-o', noisy).status, 0);
    const d = JSON.parse(run('metric', '--json', fine, noisy).stdout);
    const diag = 2 * Math.sqrt(3);
    assert.ok(d.hausdorff <= 0.01 * diag * 1.0001, `hausdorff ${d.hausdorff}`);
    assert.ok(d.rms > 0.001 * diag, `rms ${d.rms}`);
    assert.ok(Math.abs(d.psnr - 20 * Math.log10(diag / d.rms)) < 1e-9);

    // A failed write leaves nothing behind.
    const r = run('convert', base, '-o', join(dir, 'missing-dir', 'x.ply'));
    assert.notEqual(r.status, 0);
    assert.ok(!existsSync(join(dir, 'missing-dir')));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('segment: patch colours and a Table-1 row for both rules; refuses meshes without levels', () => {
  const dir = mkdtempSync(join(tmpdir(), 'patchwave-cli-'));
  try {
    const base = join(dir, 'octa.obj');
    writeFileSync(base, octahedron);
    const fine = join(dir, 'octa4.ply');
    assert.equal(run('subdivide', base, '--levels', '4', '-o', fine).status, 0);
    const noisy = join(dir, 'noisy.ply');
    assert.equal(run('noise', fine, '--amplitude', '0.01', '-o', noisy).status, 0);

    const out = join(dir, 'patches.ply');
    const r = run('segment', noisy, '-o', out, '--rule', '2');
    assert.equal(r.status, 0, r.stderr);
    assert.match(r.stdout, /# reg\. 1 +% rough +# reg\. 2 +% rough/);
    // The row: vertices, faces, then regions and rough share for rule 1 and rule 2.
    const row = r.stdout.split('\n').find((l) => l.trim().startsWith('noisy.ply'));
    assert.ok(row, r.stdout);
    const [, vtx, face, reg1, rough1, reg2, rough2] = row.trim().split(/ +/);
    assert.equal(Number(vtx), 2 + 8 * 4 ** 4 / 2);
    assert.equal(Number(face), 8 * 4 ** 4);
    for (const n of [reg1, reg2]) assert.ok(Number(n) >= 1 && Number(n) <= 8, row);
    for (const p of [rough1, rough2]) assert.match(p, /^\d+\.\d%$/);
    assert.match(r.stdout, /rule 1: classified on level 3/);
    assert.match(r.stdout, /rule 2: classified on level 0/);
    const info = JSON.parse(run('info', '--json', out).stdout);
    assert.equal(info.faces, 8 * 4 ** 4);
    assert.equal(info.subdivision_levels, 4);

    const flat = run('segment', base, '-o', join(dir, 'flat.ply'));
    assert.notEqual(flat.status, 0);
    assert.ok(oneLine(flat.stderr), flat.stderr);
    assert.match(flat.stderr, /^patchwave: error: .*octa\.obj: no subdivision connectivity/);
    assert.ok(!existsSync(join(dir, 'flat.ply')));

    const obj = run('segment', noisy, '-o', join(dir, 'patches.obj'));
    assert.notEqual(obj.status, 0);
    assert.ok(oneLine(obj.stderr), obj.stderr);
    assert.match(obj.stderr, /only PLY/);

    const badRule = run('segment', noisy, '-o', out, '--rule', '3');
    assert.notEqual(badRule.status, 0);
    assert.ok(oneLine(badRule.stderr), badRule.stderr);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('remesh and encode take an irregular mesh (npm bunny); non-manifold input is repaired', async () => {
  const { default: bunny } = await import('bunny');
  const dir = mkdtempSync(join(tmpdir(), 'patchwave-remesh-'));
  try {
    const input = writeBunny(bunny, dir);
    const out = join(dir, 'bunny_sr.ply');
    const r = run('remesh', input, '-o', out, '--levels', '2', '--json');
    assert.equal(r.status, 0, r.stderr);
    const report = JSON.parse(r.stdout);
    assert.equal(report.levels, 2);
    assert.equal(report.topology_preserved, true);
    assert.equal(report.flipped_vs_input, 0);
    assert.ok(report.psnr > 55, `psnr ${report.psnr}`);
    // Sized by quality: at least the input's vertices, at most --max-vertex-ratio (8) times them.
    assert.ok(report.vertices >= bunny.positions.length && report.vertices <= 8 * bunny.positions.length, `vertices ${report.vertices}`);
    // What was written is detected as 2 levels over the reported base.
    const info = JSON.parse(run('info', '--json', out).stdout);
    assert.equal(info.subdivision_levels, 2);
    assert.equal(info.base_faces, report.base_faces);

    // encode remeshes first; the bundle records it and rates are per input vertex (no
    // exact tail: this remesh misses the 80 dB target, see below).
    const pwb = join(dir, 'bunny.pwb');
    const e = run('encode', input, '-o', pwb, '--levels', '2', '--no-exact');
    assert.equal(e.status, 0, e.stderr);
    assert.match(e.stdout, /remeshed first/);
    assert.match(e.stdout, /exact tail: none: turned off/);
    const b = JSON.parse(run('info', '--json', pwb).stdout);
    assert.equal(b.input_vertices, bunny.positions.length);
    assert.equal(b.levels, 2);
    assert.ok(Math.abs(b.remesh.psnr - report.psnr) < 1e-6, `${b.remesh.psnr} vs ${report.psnr}`);
    assert.ok(b.remesh.rms > 0);
    assert.ok(Math.abs(b.bits_per_input_vertex - 8 * b.file_size / bunny.positions.length) < 1e-9);

    // Subdivided once, the bunny has subdivision connectivity over its own 3,674 faces:
    // incidental structure (a base many times the remesher's), remeshed like the bunny.
    const once = join(dir, 'bunny1.ply');
    assert.equal(run('subdivide', input, '--levels', '1', '-o', once).status, 0);
    const refined = run('encode', once, '-o', join(dir, 'bunny1.pwb'));
    assert.equal(refined.status, 0, refined.stderr);
    assert.match(refined.stdout, /subdivision connectivity of 1 level over a 3674-face base, more than 4 times the remesher's: taken as irregular/);
    assert.match(refined.stdout, /remeshed first/);

    // Three faces on one edge: cut into manifold sheets, and said so. Nothing but the
    // report goes out when stderr is not a terminal (no progress bar).
    const fin = join(dir, 'fin.obj');
    writeFileSync(fin, 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n');
    const cut = run('remesh', fin, '-o', join(dir, 'fin_sr.ply'));
    assert.equal(cut.status, 0, cut.stderr);
    assert.equal(cut.stderr, '');
    assert.match(cut.stdout, /repaired: cut 1 non-manifold edge into manifold sheets \(1 face left without a partner/);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('encode repairs a bowtie vertex and records it; point clouds and empty files are refused in one line', () => {
  const dir = mkdtempSync(join(tmpdir(), 'patchwave-repair-'));
  try {
    // Two octahedra touching at a vertex (the first's 5, the second's 6).
    const lines = [];
    for (const dz of [0, 2]) {
      lines.push(...octahedron.split('\n').filter((l) => l.startsWith('v ')).map((l) => {
        const [x, y, z] = l.slice(2).split(' ').map(Number);
        return `v ${x} ${y} ${z + dz}`;
      }));
    }
    lines.push(...octahedron.split('\n').filter((l) => l.startsWith('f ')));
    lines.push(...octahedron.split('\n').filter((l) => l.startsWith('f ')).map((l) =>
      'f ' + l.slice(2).split(' ').map((i) => Number(i) + 6).join(' ')));
    const bowtie = join(dir, 'bowtie.obj');
    writeFileSync(bowtie, lines.join('\n') + '\n');
    const pwb = join(dir, 'bowtie.pwb');
    const e = run('encode', bowtie, '-o', pwb, '--levels', '2', '--no-exact');  // the repaired remesh, not Draco of it
    assert.equal(e.status, 0, e.stderr);
    assert.equal(e.stderr, '');
    assert.match(e.stdout, /repaired: welded 1 duplicate vertex/);
    assert.match(e.stdout, /repaired: split 1 vertex into one copy per fan of faces \(1 vertex added\)/);
    const info = JSON.parse(run('info', '--json', pwb).stdout);
    assert.deepEqual(info.remesh.repairs, ['welded', 'split_vertices']);
    assert.equal(run('decode', pwb, '-o', join(dir, 'bowtie_dec.ply')).status, 0);

    const cloud = join(dir, 'cloud.obj');
    writeFileSync(cloud, 'v 0 0 0\nv 1 0 0\nv 0 1 0\n');
    const empty = join(dir, 'empty.obj');
    writeFileSync(empty, '');
    for (const [file, message] of [[cloud, /cloud\.obj: the file holds no faces: a point cloud of 3 vertices, which Patchwave does not code$/],
      [empty, /empty\.obj: the file is empty$/]]) {
      const r = run('encode', file, '-o', join(dir, 'x.pwb'));
      assert.notEqual(r.status, 0);
      assert.ok(oneLine(r.stderr), r.stderr);
      assert.match(r.stderr.trim(), message);
      assert.ok(!existsSync(join(dir, 'x.pwb')));
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('encode: the exact tail when the remesh misses its target, when asked, and never when told', async () => {
  const { default: bunny } = await import('bunny');
  const dir = mkdtempSync(join(tmpdir(), 'patchwave-exact-'));
  try {
    const input = writeBunny(bunny, dir);
    // The small bunny's remesh misses the 80 dB target, and Draco of it is smaller than
    // the streams would be: the bundle is the exact mesh alone.
    const only = join(dir, 'only.pwb');
    const e = run('encode', input, '-o', only, '--levels', '2');
    assert.equal(e.status, 0, e.stderr);
    assert.match(e.stdout, /exact only: 14-bit Draco of the input as the base, [\d,]+ bytes \(1\d\d\.\d dB\): the remesh reaches \d+\.\d dB, below the 80\.0 dB target, and the header, index and base \(at least [\d,]+ bytes\) would take more than 5% of it/);
    const info = JSON.parse(run('info', '--json', only).stdout);
    assert.equal(info.version, '6.0');
    assert.equal(info.levels, 0);
    assert.equal(info.exact.kind, 'base');
    assert.equal(info.exact.position_bits, 14);

    // The threshold is the remesher's own target: met. But at a step finer than that
    // remesh needs, the small bunny's streams whole take more than Draco of the input
    // alone: the tail's second reason. (At the step that follows the remesh's fidelity
    // they take fewer, and there is no tail.)
    const met = run('encode', input, '-o', join(dir, 'met.pwb'), '--levels', '2', '--remesh-psnr', '60', '--step', String(2 ** -16));
    assert.equal(met.status, 0, met.stderr);
    assert.match(met.stdout, /exact only: .*: the remesh reaches \d+\.\d dB, the target is 60\.0 dB, but Draco of the input takes [\d,]+ bytes, fewer than the [\d,]+ bytes of the bundle with the streams whole/);
    const fitted = run('encode', input, '-o', join(dir, 'fitted.pwb'), '--levels', '2', '--remesh-psnr', '60');
    assert.equal(fitted.status, 0, fitted.stderr);
    assert.match(fitted.stdout, /precision: step 2\^-\d+\.\d of the diagonal, base 12 bits: the full stream within 0\.5 dB of the remesh's \d+\.\d dB/);
    assert.match(fitted.stdout, /exact tail: none: the remesh reaches \d+\.\d dB, the target is 60\.0 dB$/m);
    // A smooth ball's remesh meets the target and its streams are the smaller: no tail.
    // (Fitted to the input, this ball's remesh reaches 92.7 dB, and streams down to that
    // take a little more than Draco's 103 dB: the full stream stops at 88 dB here.)
    const ball = writeBall(dir);
    const none = run('encode', ball, '-o', join(dir, 'ball.pwb'), '--full-psnr', '88');
    assert.equal(none.status, 0, none.stderr);
    assert.match(none.stdout, /exact tail: none: the remesh reaches \d+\.\d dB, the target is 80\.0 dB$/m);
    assert.equal(JSON.parse(run('info', '--json', join(dir, 'ball.pwb')).stdout).exact, undefined);

    // A rate target keeps a progressive part in front of the tail; --exact 12 names the precision.
    const tail = join(dir, 'tail.pwb');
    const t = run('encode', input, '-o', tail, '--base-faces', '200', '--levels', '4', '--exact', '12', '--bytes', '3000');
    assert.equal(t.status, 0, t.stderr);
    assert.match(t.stdout, /exact tail: 12-bit Draco of the input, [\d,]+ bytes \(\d+\.\d dB\): asked for/);
    const tailInfo = JSON.parse(run('info', '--json', tail).stdout);
    assert.equal(tailInfo.exact.kind, 'tail');
    assert.equal(tailInfo.exact.position_bits, 12);
    assert.equal(tailInfo.chunks.at(-1).kind, 'exact');
    assert.ok(tailInfo.chunks.at(-1).offset <= 3000);
    const exactOut = run('decode', tail, '-o', join(dir, 'exact.ply'));
    assert.match(exactOut.stdout, new RegExp(`^\\S+: ${bunny.positions.length} vertices, ${bunny.cells.length} faces from ${tailInfo.file_size} of ${tailInfo.file_size} bytes \\(the exact mesh\\)`));
    const remeshOut = run('decode', tail, '-o', join(dir, 'remesh.ply'), '--progressive');
    assert.doesNotMatch(remeshOut.stdout, /exact mesh/);
    const budget = run('decode', tail, '-o', join(dir, 'budget.ply'), '--bytes', String(tailInfo.file_size - 1));
    assert.doesNotMatch(budget.stdout, /exact mesh/);
    const m = JSON.parse(run('metric', '--json', input, join(dir, 'exact.ply')).stdout);
    assert.ok(Math.abs(m.psnr - tailInfo.exact.psnr) < 1, `${m.psnr} vs ${tailInfo.exact.psnr}`);

    // A semi-regular input that was not remeshed needs no tail.
    const octa = join(dir, 'octa.obj');
    writeFileSync(octa, octahedron);
    const fine = join(dir, 'octa4.ply');
    assert.equal(run('subdivide', octa, '--levels', '4', '-o', fine).status, 0);
    const sr = run('encode', fine, '-o', join(dir, 'octa.pwb'));
    assert.equal(sr.status, 0, sr.stderr);
    assert.match(sr.stdout, /exact tail: none: the input is semi-regular, not remeshed/);
    assert.equal(JSON.parse(run('info', '--json', join(dir, 'octa.pwb')).stdout).exact, undefined);

    // --exact and --no-exact exclude each other.
    const both = run('encode', input, '-o', join(dir, 'x.pwb'), '--exact', '--no-exact');
    assert.notEqual(both.status, 0);
    assert.ok(oneLine(both.stderr), both.stderr);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
