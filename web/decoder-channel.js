// DecoderChannel: one model's conversation with a decoding worker (patchwave-worker.js),
// which holds the WebAssembly module: the only reader of the bundle format. Requests go
// out as messages, their bytes transferred rather than copied; answers come back to the
// handlers given. One worker serves several models: every message carries `bundle`, the
// channel's number, and the loader's pool hands each channel the answers for its number.
//
//   page -> worker                          worker -> page
//   probe {bytes}                           probed {prefix}: what the first bytes tell
//                                             (the module's bundlePrefix), or {error}
//   preview {bytes, crc32}                  geometry {preview: true} (the base chunk,
//                                             before the index, if its CRC holds), previewed
//   open {bytes, target}                    opened {index, baseRange}
//   base {bytes}                            based {ms, counts}, then geometry
//   feed {stream, bytes, end}               geometry (later), or streamError {stream, message}
//   suppress {streams}                      streams shown without details (kept, re-fed later)
//   exact {bytes}                           geometry {exact: true} (the exact tail's mesh:
//                                             the input's connectivity, no patches, no
//                                             morph; later changes are taken but not
//                                             shown until progressive), or exactError
//                                             {message} (a damaged tail: the streams'
//                                             surface stays)
//   progressive                             the streams' surface again, after the exact
//                                             mesh (no morph from it)
//   target {depth}                          finest depth to show
//   pending {patches}                       patches still waiting for data the view wants:
//                                             drawn as deep as their data reaches, the
//                                             others at the finest depth
//   visibility {matrix, width, height, key} visible {hidden, key}: the patches a view
//                                             (model-to-clip matrix, buffer size) sees no
//                                             pixel of, on the surface last sent
//   ack                                     the last geometry is shown (its morph ended):
//                                             send the next
//   close
//   (any)                                   error {stage, message}
// Streams are the decoder's numbers (patches first, then seams). A geometry message
// holds a whole surface: positions, normals, faces (a depth per patch, stitched), patch
// ids, the geomorph's start positions and normals, and `seq`: how many of the messages
// that may change the surface (all above from base on but ack and close, each numbered
// by the channel) it includes, ack, close and visibility apart. The next goes out once
// the page acknowledged this one. The exact mesh's geometry ({exact: true}) has buffers
// of its own size, its start equal to its end and every patch id 0; while it is shown
// the worker sends no other surface (the changes it takes meanwhile are in the one that
// follows progressive).
export class DecoderChannel {
  // slot: the loader's worker {worker, users, listeners, readyMs}; handlers: {opened,
  // based, geometry, streamError, exactError, error}, each called with the worker's message.
  constructor(slot, id, handlers) {
    this.slot = slot;
    this.id = id;
    this.handlers = handlers;
    this.answers = new Map();  // 'probed' | 'previewed' -> {resolve, reject} of the request waiting
    this.closed = false;
    this.seq = 0;              // messages sent that may change the surface
    slot.listeners.set(id, (message) => this.receive(message));
  }

  // Time the worker took to load its modules (0 until it has).
  get readyMs() { return this.slot.readyMs ?? 0; }

  post(message, transfer = []) {
    if (this.closed) return;
    this.slot.worker.postMessage({ ...message, bundle: this.id }, transfer);
  }

  // Posts a request whose answer comes as `answer`; one of each kind at a time.
  ask(answer, message, transfer) {
    return new Promise((resolve, reject) => {
      this.answers.set(answer, { resolve, reject });
      this.post(message, transfer);
    });
  }

  // What the first bytes of the file tell (see the module's bundlePrefix): a copy goes.
  probe(bytes) { return this.ask('probed', { type: 'probe', bytes }, [bytes.buffer]).then((m) => m.prefix); }
  // The base chunk's bytes before the index is open: shown if its CRC holds.
  preview(bytes, crc32) { return this.ask('previewed', { type: 'preview', bytes, crc32 }, [bytes.buffer]); }
  open(bytes, target) { this.post({ type: 'open', bytes, target }, [bytes.buffer]); }
  setBase(bytes) { this.change({ type: 'base', bytes }, [bytes.buffer]); }
  feed(stream, bytes, end) { this.change({ type: 'feed', stream, bytes, end }, [bytes.buffer]); }
  suppress(streams) { this.change({ type: 'suppress', streams }); }
  // The exact tail's chunk, whole: its mesh becomes the surface (until progressive()).
  exact(bytes) { this.change({ type: 'exact', bytes }, [bytes.buffer]); }
  // The streams' surface again, after the exact mesh.
  progressive() { this.change({ type: 'progressive' }); }
  target(depth) { this.change({ type: 'target', depth }); }
  pending(patches) { this.change({ type: 'pending', patches }); }
  visibility(matrix, width, height, key) { this.post({ type: 'visibility', matrix, width, height, key }); }
  // A message that may change the surface, numbered (geometry says up to which it holds).
  change(message, transfer) { this.post({ ...message, seq: ++this.seq }, transfer); }
  // The last geometry received holds every change sent.
  upToDate(geometry) { return !!geometry && geometry.seq === this.seq; }
  ack() { this.post({ type: 'ack' }); }

  close() {
    this.post({ type: 'close' });
    this.closed = true;
    this.slot.listeners.delete(this.id);
    this.cancelAnswers();
  }

  // Requests still waiting end (as cancelled): the worker failed, or the model closed.
  cancelAnswers() {
    for (const { reject } of this.answers.values()) reject(new DOMException('no answer', 'AbortError'));
    this.answers.clear();
  }

  receive(m) {
    if (this.closed) return;
    const waiting = this.answers.get(m.type);
    if (waiting) {
      this.answers.delete(m.type);
      if (m.error) waiting.reject(new Error(m.error));
      else waiting.resolve(m);
      return;
    }
    // The model hears of the failure itself (handlers.error).
    if (m.type === 'error') this.cancelAnswers();
    this.handlers[m.type]?.(m);
  }
}
