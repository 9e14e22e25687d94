// Shared helpers of the Node tests (not a test file itself).
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('../../', import.meta.url));

// The native command-line tool built in the same test run (PATCHWAVE_BIN overrides).
export function nativeTool() {
  const path = process.env.PATCHWAVE_BIN ?? `${root}build/bin/patchwave`;
  if (!existsSync(path)) throw new Error(`native patchwave not built: ${path}`);
  return path;
}
