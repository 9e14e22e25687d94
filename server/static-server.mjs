// Patchwave's development static server: what any static host that serves byte ranges
// gives a viewer, plus an access log of the ranges served.
//
// - GET and HEAD; single byte ranges (206 + Content-Range; "a-b", "a-", suffix "-n");
//   416 for an unsatisfiable range; a Range it cannot honour (several ranges, garbage)
//   is ignored and the whole file sent (200), as HTTP allows.
// - Strong ETag and Last-Modified; If-Range (a stale validator gets the whole file) and
//   If-None-Match (304).
// - MIME types for the viewer's files (.wasm is application/wasm), CORS for embedding.
// - No byte outside the root: "..", encoded dots and backslashes are refused, and a
//   path is served only if its real path (symlinks resolved) lies inside the root's.
import http from 'node:http';
import fs from 'node:fs';
import fsp from 'node:fs/promises';
import path from 'node:path';

const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.map': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.pwb': 'application/octet-stream',
  '.drc': 'application/octet-stream',
  '.bin': 'application/octet-stream',
  '.glb': 'model/gltf-binary',
  '.gltf': 'model/gltf+json',
  '.ply': 'application/octet-stream',
  '.obj': 'text/plain; charset=utf-8',
  '.png': 'image/png',
  '.jpg': 'image/jpeg',
  '.svg': 'image/svg+xml',
  '.ico': 'image/x-icon',
  '.txt': 'text/plain; charset=utf-8',
  '.md': 'text/markdown; charset=utf-8',
};

export function contentType(file) {
  return MIME[path.extname(file).toLowerCase()] ?? 'application/octet-stream';
}

// The one byte range a Range header asks for, for a file of `size` bytes:
// {start, end} (inclusive), 'unsatisfiable', or null (no usable single range: send all).
export function parseRange(header, size) {
  if (typeof header !== 'string') return null;
  const m = /^\s*bytes\s*=\s*(\d*)\s*-\s*(\d*)\s*$/i.exec(header);
  if (!m) return null;  // garbage, other units, or several ranges
  const [, first, last] = m;
  if (first === '' && last === '') return null;
  // Digits beyond 2^53 cannot name a byte of any file we serve.
  const big = (s) => s.length > 15;
  if (first === '') {
    if (big(last)) return size > 0 ? { start: 0, end: size - 1 } : 'unsatisfiable';
    const n = Number(last);
    if (n === 0 || size === 0) return 'unsatisfiable';
    return { start: Math.max(0, size - n), end: size - 1 };
  }
  if (big(first)) return 'unsatisfiable';
  const start = Number(first);
  if (start >= size) return 'unsatisfiable';
  let end = last === '' || big(last) ? size - 1 : Number(last);
  if (end < start) return null;  // invalid range: ignored
  end = Math.min(end, size - 1);
  return { start, end };
}

// The file a request path names inside `root`, or an HTTP status to refuse it with.
async function resolveFile(root, realRoot, urlPath) {
  let decoded;
  try {
    decoded = decodeURIComponent(urlPath);
  } catch {
    return { status: 400 };
  }
  if (decoded.includes('\0') || decoded.includes('\\')) return { status: 400 };
  const segments = decoded.split('/');
  if (segments.some((s) => s === '..' || s === '.')) return { status: 403 };
  let file = path.join(root, ...segments.filter((s) => s !== ''));
  let real;
  try {
    real = await fsp.realpath(file);
  } catch {
    return { status: 404 };
  }
  if (real !== realRoot && !real.startsWith(realRoot + path.sep)) return { status: 403 };
  let stat = await fsp.stat(real);
  if (stat.isDirectory()) {
    file = path.join(real, 'index.html');
    try {
      real = await fsp.realpath(file);
      stat = await fsp.stat(real);
    } catch {
      return { status: 404 };
    }
    if (!real.startsWith(realRoot + path.sep)) return { status: 403 };
  }
  if (!stat.isFile()) return { status: 404 };
  return { file: real, stat };
}

export function createStaticServer({
  root,
  mounts = [],
  ranges = true,
  delayMs = 0,
  log = (line) => console.log(line),
  headersTimeoutMs = 10_000,
  requestTimeoutMs = 30_000,
  maxHeaderSize = 16 * 1024,
} = {}) {
  // The root serves '/'; each mount [urlPrefix, dir] serves the paths under its prefix
  // (the longest prefix wins), e.g. ['/wasm/', 'wasm'] for a viewer assembled from folders.
  const roots = [['/', root], ...mounts].map(([prefix, dir]) => {
    const p = prefix.endsWith('/') ? prefix : `${prefix}/`;
    const absolute = path.resolve(dir);
    return { prefix: p, absolute, real: fs.realpathSync(absolute) };
  }).sort((a, b) => b.prefix.length - a.prefix.length);

  // Node checks the header and request deadlines on this interval (default 30 s).
  const connectionsCheckingInterval = Math.min(1000, headersTimeoutMs);
  const server = http.createServer({ maxHeaderSize, connectionsCheckingInterval }, async (req, res) => {
    const started = Date.now();
    let rangeNote = '-';
    let sent = 0;
    const finish = (status, headers = {}, body = null) => {
      res.writeHead(status, headers);
      if (body && req.method !== 'HEAD') {
        sent = body.length;
        res.end(body);
      } else res.end();
    };
    res.on('finish', () =>
      log(`${new Date(started).toISOString()} ${req.method} ${req.url} ${res.statusCode} ${sent} ${rangeNote}`));

    res.setHeader('Access-Control-Allow-Origin', '*');
    res.setHeader('Access-Control-Expose-Headers', 'Content-Range, Content-Length, ETag, Accept-Ranges');
    if (req.method === 'OPTIONS') {
      return finish(204, {
        'Access-Control-Allow-Methods': 'GET, HEAD, OPTIONS',
        'Access-Control-Allow-Headers': 'Range, If-Range, If-None-Match',
        'Access-Control-Max-Age': '600',
      });
    }
    if (req.method !== 'GET' && req.method !== 'HEAD') return finish(405, { Allow: 'GET, HEAD, OPTIONS' });

    const urlPath = (req.url ?? '/').split('?')[0].split('#')[0];
    if (!urlPath.startsWith('/')) return finish(400);
    if (req.headers.range && !ranges) rangeNote = `ignored ${req.headers.range}`;
    const mount = roots.find((r) => urlPath.startsWith(r.prefix) || `${urlPath}/` === r.prefix);
    let target;
    try {
      target = await resolveFile(mount.absolute, mount.real, `/${urlPath.slice(mount.prefix.length)}`);
    } catch {
      target = { status: 500 };
    }
    if (target.status) return finish(target.status, { 'Content-Type': 'text/plain' }, Buffer.from(`${target.status}\n`));

    const { file, stat } = target;
    const size = stat.size;
    const etag = `"${size.toString(16)}-${Math.floor(stat.mtimeMs).toString(16)}"`;
    const headers = {
      'Content-Type': contentType(file),
      'Accept-Ranges': ranges ? 'bytes' : 'none',
      ETag: etag,
      'Last-Modified': stat.mtime.toUTCString(),
      'Cache-Control': 'no-cache',
    };
    if (req.headers['if-none-match'] === etag && !req.headers.range) return finish(304, headers);

    // ranges: false stands for hosts that ignore Range (every GET gets the whole file).
    let range = ranges ? parseRange(req.headers.range, size) : null;
    const ifRange = req.headers['if-range'];
    if (range && ifRange !== undefined && ifRange !== etag && ifRange !== headers['Last-Modified']) range = null;
    if (range === 'unsatisfiable') {
      rangeNote = req.headers.range;
      return finish(416, { ...headers, 'Content-Range': `bytes */${size}` });
    }
    const start = range ? range.start : 0;
    const end = range ? range.end : size - 1;
    const length = size === 0 ? 0 : end - start + 1;
    if (range) {
      rangeNote = `${start}-${end}`;
      headers['Content-Range'] = `bytes ${start}-${end}/${size}`;
    }
    headers['Content-Length'] = String(length);
    // delayMs: a slow network for tests (time to first byte of each file response); a
    // number, or a function of the URL path giving one.
    const delay = typeof delayMs === 'function' ? delayMs(urlPath) : delayMs;
    if (delay) await new Promise((resolve) => setTimeout(resolve, delay));
    if (res.destroyed) return;
    res.writeHead(range ? 206 : 200, headers);
    if (req.method === 'HEAD' || length === 0) return res.end();
    const stream = fs.createReadStream(file, { start, end });
    stream.on('data', (chunk) => { sent += chunk.length; });
    stream.on('error', () => res.destroy());
    res.on('close', () => stream.destroy());
    stream.pipe(res);
  });
  // Slow or silent clients are cut off rather than holding sockets.
  server.headersTimeout = headersTimeoutMs;
  server.requestTimeout = requestTimeoutMs;
  server.keepAliveTimeout = 5_000;
  return server;
}
