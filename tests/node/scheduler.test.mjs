// The viewer's stream scheduler (web/scheduler.js): what it fetches first and what it skips.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { streamsOf, errorAt, remeshErrorAt, projectedError, nextEnd, boxInFrustum, facesAway, plan } from '../../web/scheduler.js';
import { DEFAULT_SETTINGS, withSettings } from '../../web/settings.js';

const box = (cx, cy, cz, h = 0.5) => ({ min: [cx - h, cy - h, cz - h], max: [cx + h, cy + h, cz + h] });
const truncation = [{ bytes: 100, rmsError: 0.1 }, { bytes: 1000, rmsError: 0.01 }, { bytes: 5000, rmsError: 0.001 }];
const patch = (over) => ({ offset: 0, length: 5000, cluster: 1, truncation, box: box(0, 0, 0), cone: { axis: [0, 0, 1], cos: -1 }, ...over });

// A camera at z = 10 looking down -z with a 90° field of view: planes n·x + d >= 0 inside.
const s = Math.SQRT1_2;
const view = {
  eye: [0, 0, 10], focalPx: 500,
  planes: [[s, 0, -s, 10 * s], [-s, 0, -s, 10 * s], [0, s, -s, 10 * s], [0, -s, -s, 10 * s], [0, 0, -1, 9.9], [0, 0, 1, 90]],
};

test('streams: one per patch, then one per seam with the union of its patches\' boxes', () => {
  const index = { patches: [patch({ box: box(0, 0, 0) }), patch({ offset: 5000, box: box(2, 0, 0) })],
    seams: [{ offset: 10000, length: 50, patches: [0, 1] }] };
  const streams = streamsOf(index);
  assert.deepEqual(streams.map((x) => x.id), ['p0', 'p1', 's0']);
  assert.deepEqual(streams.map((x) => x.stream), [0, 1, 2], 'the decoder\'s stream numbers');
  assert.deepEqual(streams[2].patches, [0, 1]);
  assert.deepEqual(streams[2].box, { min: [-0.5, -0.5, -0.5], max: [2.5, 0.5, 0.5] });
  assert.deepEqual(streams[2].truncation, [{ bytes: 50, rmsError: 0 }]);
});

test('errorAt and nextEnd follow the truncation table', () => {
  const [st] = streamsOf({ patches: [patch({})] });
  assert.ok(errorAt(st, 0) > 0.1);
  assert.equal(errorAt(st, 100), 0.1);
  assert.equal(errorAt(st, 999), 0.1);
  assert.equal(errorAt(st, 5000), 0.001);
  assert.equal(nextEnd(st, 0, { minRequest: 10, maxRequest: 100000 }), 100);
  assert.equal(nextEnd(st, 0, { minRequest: 500, maxRequest: 100000 }), 1000);
  assert.equal(nextEnd(st, 1000, { minRequest: 500, maxRequest: 2000 }), 3000);
  assert.equal(nextEnd(st, 4900, { minRequest: 500, maxRequest: 2000 }), 5000);
});

test('errorAt projects the bound on what is still missing, not the RMS, when the table has one', () => {
  const bounded = [{ bytes: 0, rmsError: 0.01, maxError: 0.5 }, { bytes: 1000, rmsError: 0.001, maxError: 0.2 }, { bytes: 5000, rmsError: 0, maxError: 0 }];
  const [st] = streamsOf({ patches: [patch({ truncation: bounded })] });
  assert.equal(errorAt(st, 0), 0.5);
  assert.equal(errorAt(st, 999), 0.5);
  assert.equal(errorAt(st, 1000), 0.2);
  assert.equal(errorAt(st, 5000), 0);
  // A stream whose RMS share is far below a pixel still refines while its bound is not.
  const wanted = plan([st], new Map([[st.id, { received: 1000 }]]), { ...view, pixelThreshold: 0.5 });
  assert.equal(wanted.length, 1);
  assert.ok(wanted[0].errorPx > 0.5 && (0.001 * view.focalPx) / 9.5 < 0.5, JSON.stringify(wanted[0]));
});

test('remeshErrorAt: a stream cut by rate control still lacks, once whole, what the cut left out', () => {
  const bounded = [{ bytes: 0, rmsError: 0.01, maxError: 0.5 }, { bytes: 1000, rmsError: 0.001, maxError: 0.2 }, { bytes: 5000, rmsError: 0.0005, maxError: 0 }];
  const [whole] = streamsOf({ patches: [patch({ truncation: bounded, complete: true })] });
  const [cut] = streamsOf({ patches: [patch({ truncation: bounded, complete: false })] });
  assert.equal(whole.complete, true);
  assert.equal(streamsOf({ patches: [patch({})] })[0].complete, true, 'an index without the flag: whole');
  assert.equal(remeshErrorAt(whole, 5000), 0);
  assert.equal(remeshErrorAt(whole, 1000), 0.2);
  // The scheduler has nothing more to fetch of either; the cut one still lacks its cut.
  assert.equal(errorAt(cut, 5000), 0);
  assert.equal(remeshErrorAt(cut, 5000), 0.2);
  assert.equal(remeshErrorAt(cut, 999), 0.5);
  // Projected at the nearest point of the box's bounding sphere.
  const r = Math.sqrt(0.75);
  assert.ok(Math.abs(projectedError(0.2, box(0, 0, 0), view) - (0.2 * view.focalPx) / (10 - r)) < 1e-12);
});

test('frustum: boxes in front are in, boxes behind or far aside are out', () => {
  assert.ok(boxInFrustum(box(0, 0, 0), view.planes));
  assert.ok(!boxInFrustum(box(0, 0, 20), view.planes));
  assert.ok(!boxInFrustum(box(30, 0, 0), view.planes));
});

test('normal cone: a narrow cone pointing away from the eye faces away; wide cones never do', () => {
  assert.ok(facesAway(box(0, 0, 0), { axis: [0, 0, -1], cos: 0.95 }, view.eye));
  assert.ok(!facesAway(box(0, 0, 0), { axis: [0, 0, 1], cos: 0.95 }, view.eye));
  assert.ok(!facesAway(box(0, 0, 0), { axis: [0, 0, -1], cos: -1 }, view.eye));
  assert.ok(!facesAway(box(0, 0, 0), { axis: [0, 0, -1], cos: 0 }, view.eye));
  // Seen from the side, the same cone may face the eye.
  assert.ok(!facesAway(box(0, 0, 0), { axis: [0, 0, -1], cos: 0.95 }, [10, 0, 0]));
});

test('plan: the ROI first, then by projected error; hidden and back-facing streams are skipped', () => {
  const index = { patches: [
    patch({ box: box(0, 0, 0) }),                                      // p0 centre
    patch({ offset: 5000, box: box(0, 0, 5) }),                        // p1 nearer: larger on screen
    patch({ offset: 10000, box: box(0, 0, 20) }),                      // p2 behind the eye
    patch({ offset: 15000, box: box(1, 0, 0), cone: { axis: [0, 0, -1], cos: 0.95 } }),  // p3 faces away
  ] };
  const streams = streamsOf(index);
  const state = new Map();
  const at = { ...view, pixelThreshold: 0.5 };  // the threshold this table was made for
  let ranked = plan(streams, state, at);
  assert.deepEqual(ranked.map((w) => w.stream.id), ['p1', 'p0']);
  ranked = plan(streams, state, { ...at, roi: new Set([0]) });
  assert.deepEqual(ranked.map((w) => w.stream.id), ['p0', 'p1']);
  assert.equal(ranked[0].roi, true);
  // A ROI is fetched even when out of view.
  ranked = plan(streams, state, { ...at, roi: new Set([2]) });
  assert.equal(ranked[0].stream.id, 'p2');
  // Received, failed and suppressed streams drop out; the next range starts where data ends.
  state.set('p1', { received: 5000 });
  state.set('p0', { received: 1000 });
  ranked = plan(streams, state, at, { minRequest: 10 });
  assert.deepEqual(ranked.map((w) => [w.stream.id, w.start, w.end]), [['p0', 1000, 5000]]);
  assert.deepEqual(plan(streams, state, { ...at, suppressed: new Set(['p0']) }), []);
  state.set('p0', { received: 1000, failed: true });
  assert.deepEqual(plan(streams, state, at), []);
});

test('plan: a stream whose error projects below the threshold is not fetched; closer, it is', () => {
  const streams = streamsOf({ patches: [patch({})] });
  const state = new Map([['p0', { received: 1000 }]]);  // error 0.01 world units
  // At distance ~9.1: 0.01 * 500 / 9.1 = 0.55 px.
  assert.equal(plan(streams, state, { ...view, pixelThreshold: 1 }).length, 0);
  assert.equal(plan(streams, state, { ...view, pixelThreshold: 0.5 }).length, 1);
  assert.equal(plan(streams, state, { ...view, eye: [0, 0, 3], planes: null, pixelThreshold: 1 }).length, 1);
});

test('settings: one set of named defaults, the scheduler\'s among them; changes checked and clamped', () => {
  const [st] = streamsOf({ patches: [patch({ truncation: [{ bytes: 200000, rmsError: 0 }], length: 200000 })] });
  assert.equal(nextEnd(st, 0), DEFAULT_SETTINGS.maxRequest);
  assert.equal(nextEnd(st, 0, { maxRequest: 100 }), 100);
  const changed = withSettings(DEFAULT_SETTINGS, { indexGuess: 0, maxInFlight: '4', pixelThreshold: 2, maxDepth: Infinity });
  assert.deepEqual([changed.indexGuess, changed.maxInFlight, changed.pixelThreshold, changed.maxDepth], [1, 4, 2, Infinity]);
  assert.equal(DEFAULT_SETTINGS.indexGuess, 2048, 'the defaults stay as they are');
  assert.throws(() => withSettings(DEFAULT_SETTINGS, { indexGues: 10 }), /unknown setting indexGues/);
  // The exact tail's setting is one of three words (true and false: always and never).
  assert.equal(DEFAULT_SETTINGS.exact, 'auto');
  assert.equal(withSettings(DEFAULT_SETTINGS, { exact: 'always' }).exact, 'always');
  assert.equal(withSettings(DEFAULT_SETTINGS, { exact: false }).exact, 'never');
  assert.throws(() => withSettings(DEFAULT_SETTINGS, { exact: 'sometimes' }), /exact must be auto, always, never, not sometimes/);
});
