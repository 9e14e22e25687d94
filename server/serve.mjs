// Serves a folder over HTTP for development and tests:
//   node server/serve.mjs [--root DIR] [--port N] [--host 127.0.0.1] [--quiet]
import { parseArgs } from 'node:util';
import { createStaticServer } from './static-server.mjs';

const { values } = parseArgs({
  options: {
    root: { type: 'string', default: '.' },
    port: { type: 'string', default: '8080' },
    host: { type: 'string', default: '127.0.0.1' },
    quiet: { type: 'boolean', default: false },
  },
});
const port = Number(values.port);
if (!Number.isInteger(port) || port < 0 || port > 65535) {
  console.error(`serve: bad port ${values.port}`);
  process.exit(2);
}
const server = createStaticServer({ root: values.root, log: values.quiet ? () => {} : undefined });
server.on('error', (e) => {
  console.error(`serve: ${e.message}`);
  process.exit(1);
});
server.listen(port, values.host, () => {
  const { port: actual } = server.address();
  console.log(`serving ${values.root} at http://${values.host}:${actual}/`);
});
