// The viewer's side of the worker protocol (web/decoder-channel.js), with a stand-in for
// the worker: messages carry the channel's number, bytes are transferred, answers reach
// the request that waits for them, and a failure ends what waits.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { DecoderChannel } from '../../web/decoder-channel.js';

// A loader's worker slot whose worker records what it is sent.
function slot() {
  const sent = [];
  return { sent, users: 1, listeners: new Map(), readyMs: 0, worker: { postMessage: (m, transfer) => sent.push({ m, transfer }) } };
}

test('requests carry the bundle number and transfer their bytes', () => {
  const s = slot();
  const channel = new DecoderChannel(s, 7, {});
  const bytes = new Uint8Array(16);
  channel.feed(3, bytes, true);
  channel.suppress([1, 2]);
  channel.ack();
  const tail = new Uint8Array(8);
  channel.exact(tail);
  channel.progressive();
  assert.deepEqual(s.sent.map(({ m }) => [m.type, m.bundle]),
    [['feed', 7], ['suppress', 7], ['ack', 7], ['exact', 7], ['progressive', 7]]);
  assert.deepEqual(s.sent[0].m.stream, 3);
  assert.equal(s.sent[0].transfer[0], bytes.buffer);
  assert.deepEqual(s.sent[1].transfer, []);
  assert.equal(s.sent[3].transfer[0], tail.buffer);
});

test('answers go to the request waiting for them; other messages to the handlers', async () => {
  const s = slot();
  const heard = [];
  const channel = new DecoderChannel(s, 1, { opened: (m) => heard.push(m.type), geometry: (m) => heard.push(m.type) });
  const probe = channel.probe(new Uint8Array(4));
  s.listeners.get(1)({ type: 'opened', bundle: 1 });
  s.listeners.get(1)({ type: 'probed', bundle: 1, prefix: { needed: 0, headerAndIndexSize: 900 } });
  assert.deepEqual(await probe, { needed: 0, headerAndIndexSize: 900 });
  const refused = channel.probe(new Uint8Array(4));
  s.listeners.get(1)({ type: 'probed', bundle: 1, error: 'patchwave: not a Patchwave bundle (bad magic)' });
  await assert.rejects(refused, /not a Patchwave bundle/);
  s.listeners.get(1)({ type: 'geometry', bundle: 1 });
  assert.deepEqual(heard, ['opened', 'geometry']);
});

test('a worker failure ends the waiting requests and reaches the model; close ends the rest', async () => {
  const s = slot();
  const errors = [];
  const channel = new DecoderChannel(s, 2, { error: (m) => errors.push(m.message) });
  const preview = channel.preview(new Uint8Array(8), 123);
  s.listeners.get(2)({ type: 'error', message: 'worker: failed to start' });
  await assert.rejects(preview, { name: 'AbortError' });
  assert.deepEqual(errors, ['worker: failed to start']);
  const probe = channel.probe(new Uint8Array(4));
  channel.close();
  await assert.rejects(probe, { name: 'AbortError' });
  assert.equal(s.sent.at(-1).m.type, 'close');
  assert.equal(s.listeners.has(2), false);
  channel.ack();
  assert.equal(s.sent.at(-1).m.type, 'close', 'nothing is sent once closed');
});
