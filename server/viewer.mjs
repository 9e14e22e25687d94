// Serves the browser viewer from the repository's folders, laid out as a static host
// would hold a deployed copy (see web/README.md):
//   /            web/            the page, loader, worker, custom element
//   /wasm/       wasm/           dist/ (the decoder module: index.mjs, patchwave.wasm)
//   /three/      node_modules/three
//   /models/     --models DIR    the bundles (default build/sample)
//   node server/viewer.mjs [--models DIR] [--port N] [--host 127.0.0.1] [--no-range]
//                          [--log FILE] [--quiet] [--src NAME.pwb]   (NAME: the page's model)
// --no-range: answer every GET with the whole file (200), as a host that ignores Range.
// --log FILE: the access log (time, method, path, status, bytes sent, range) to a file.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { createStaticServer } from './static-server.mjs';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

// The mounts of the viewer's site, for this server and for tests.
export function viewerMounts(models) {
  return {
    root: path.join(repo, 'web'),
    mounts: [
      ['/wasm/', path.join(repo, 'wasm')],
      ['/three/', path.join(repo, 'node_modules/three')],
      ['/models/', models],
    ],
  };
}

// Everything the viewer needs is there (the module is built, three is installed).
export function checkViewerFiles() {
  const need = [
    ['wasm/dist/patchwave.wasm', 'bash .ci/build wasm'],
    ['wasm/dist/index.mjs', 'bash .ci/build wasm'],
    ['node_modules/three/build/three.module.js', 'npm ci'],
  ];
  return need.filter(([f]) => !fs.existsSync(path.join(repo, f))).map(([f, fix]) => `${f} is missing (run ${fix})`);
}

export function createViewerServer({ models, ranges = true, delayMs = 0, log }) {
  return createStaticServer({ ...viewerMounts(models), ranges, delayMs, log });
}

if (process.argv[1] && fileURLToPath(import.meta.url) === path.resolve(process.argv[1])) {
  const { values } = parseArgs({
    options: {
      models: { type: 'string', default: path.join(repo, 'build/sample') },
      port: { type: 'string', default: '8080' },
      host: { type: 'string', default: '127.0.0.1' },
      'no-range': { type: 'boolean', default: false },
      log: { type: 'string' },
      quiet: { type: 'boolean', default: false },
      src: { type: 'string' },
    },
  });
  const missing = checkViewerFiles();
  if (!fs.existsSync(values.models)) missing.push(`${values.models} (the models folder) does not exist`);
  if (missing.length) {
    console.error(`viewer: ${missing.join('; ')}`);
    process.exit(2);
  }
  const port = Number(values.port);
  if (!Number.isInteger(port) || port < 0 || port > 65535) {
    console.error(`viewer: bad port ${values.port}`);
    process.exit(2);
  }
  const file = values.log ? fs.createWriteStream(values.log, { flags: 'a' }) : null;
  const log = (line) => {
    if (file) file.write(`${line}\n`);
    if (!values.quiet) console.log(line);
  };
  const server = createViewerServer({ models: path.resolve(values.models), ranges: !values['no-range'], log });
  server.on('error', (e) => {
    console.error(`viewer: ${e.message}`);
    process.exit(1);
  });
  server.listen(port, values.host, () => {
    const { port: actual } = server.address();
    console.log(`Patchwave viewer: http://${values.host}:${actual}/${values.src ? `?src=models/${values.src}` : ""}  (models from ${values.models}` +
      `${values['no-range'] ? ', Range ignored' : ''}; Ctrl-C stops)`);
  });
}
