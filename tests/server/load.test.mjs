// A short bounded load on loopback: no errors, no wrong bytes (figures in the output).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { runLoad, formatLoad } from './load.mjs';

test('random ranges under concurrent load: every body right', async () => {
  const r = await runLoad({ seconds: 3, clients: 32 });
  console.log(formatLoad(r));
  assert.ok(r.requests > 100, `only ${r.requests} requests`);
  assert.equal(r.errors, 0);
  assert.equal(r.wrong, 0);
});
