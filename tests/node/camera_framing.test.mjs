// The camera attributes as <model-viewer> reads them, and the framing of the bounding
// sphere (web/camera-framing.js).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  boundingSphere, defaultOrbit, framingDistance, orbitLimits, orbitOffset, parseFov, parseOrbit, parseTarget, radiusLimits,
  radiusOf,
} from '../../web/camera-framing.js';

const deg = Math.PI / 180;
const close = (a, b, what) => assert.ok(Math.abs(a - b) < 1e-9, `${what}: ${a} vs ${b}`);

test('camera-orbit: angles in deg or rad, radius in %, m, cm or mm; auto and junk fall back', () => {
  const d = defaultOrbit();
  close(d.theta, 0, 'default theta');
  close(d.phi, 75 * deg, 'default phi');
  assert.deepEqual(d.radius, { percent: 105 });
  const o = parseOrbit('90deg 1.2rad 2.5m', d);
  close(o.theta, 90 * deg, 'theta');
  close(o.phi, 1.2, 'phi');
  assert.equal(o.radius, 2.5);
  assert.equal(parseOrbit('0deg 0deg 50cm', d).radius, 0.5);
  const partial = parseOrbit('auto 45deg', d);
  close(partial.theta, 0, 'auto theta');
  close(partial.phi, 45 * deg, 'phi');
  assert.deepEqual(partial.radius, { percent: 105 });
  assert.deepEqual(parseOrbit('left 10furlongs', d), d);
  const limits = orbitLimits(null, 'Infinity 120deg 200%');
  assert.equal(limits.min.theta, -Infinity);
  close(limits.min.phi, 22.5 * deg, 'min phi');
  close(limits.max.phi, 120 * deg, 'max phi');
  assert.deepEqual(limits.max.radius, { percent: 200 });
});

test('camera-target, field-of-view', () => {
  assert.deepEqual(parseTarget('auto 1m 20cm', [5, 6, 7]), [5, 1, 0.2]);
  assert.deepEqual(parseTarget(null, [5, 6, 7]), [5, 6, 7]);
  close(parseFov('auto'), 30 * deg, 'auto fov');
  close(parseFov('45deg'), 45 * deg, 'fov');
  close(parseFov('200deg'), 30 * deg, 'an impossible fov');
});

test('the bounding sphere fills the narrower side of the view at 100 %', () => {
  const { centre, radius } = boundingSphere({ min: [-1, -2, -2], max: [1, 2, 2] });
  assert.deepEqual(centre, [0, 0, 0]);
  close(radius, 3, 'radius');
  const fov = 30 * deg;
  const wide = framingDistance(radius, fov, 2);
  close(radius / wide, Math.sin(fov / 2), 'landscape: the vertical field');
  const tall = framingDistance(radius, fov, 0.5);
  assert.ok(tall > wide, 'portrait: the horizontal field, narrower');
  close(radiusOf({ percent: 105 }, wide, 0), 1.05 * wide, '105 %');
  const zoom = radiusLimits(orbitLimits(null, null), wide);
  assert.ok(zoom.min < 0.1 * wide && zoom.max > 2 * wide);
});

test('orbit offsets: theta 0 is the front (+z, y up; -y when z is up), phi from the up axis', () => {
  const at = (theta, phi, up) => orbitOffset(theta, phi, 1, up).map((x) => Math.round(x * 1e9) / 1e9 + 0);
  assert.deepEqual(at(0, 90 * deg, 'y'), [0, 0, 1]);
  assert.deepEqual(at(90 * deg, 90 * deg, 'y'), [1, 0, 0]);
  assert.deepEqual(at(0, 0, 'y'), [0, 1, 0]);
  assert.deepEqual(at(0, 90 * deg, 'z'), [0, -1, 0]);
  assert.deepEqual(at(0, 0, 'z'), [0, 0, 1]);
});
