// No C++ function longer than 120 lines (Universal Ctags' start..end) in the folders
// given; JavaScript has eslint's max-lines-per-function for the same limit.
//   node tests/lint/function-length.mjs codec wasm
import { spawnSync } from 'node:child_process';

const limit = 120;
const folders = process.argv.slice(2);
const ctags = spawnSync('ctags', ['-R', '--languages=C++', '--kinds-C++=f', '--fields=+ne', '--output-format=json',
  '-f', '-', ...folders], { encoding: 'utf8', maxBuffer: 64 << 20 });
if (ctags.error || ctags.status !== 0) {
  console.error(`function-length: ctags failed: ${ctags.error?.message ?? ctags.stderr}`);
  process.exit(2);
}
const long = [];
for (const line of ctags.stdout.split('\n')) {
  if (!line) continue;
  const tag = JSON.parse(line);
  if (tag._type !== 'tag' || tag.end === undefined) continue;
  const lines = tag.end - tag.line + 1;
  if (lines > limit) long.push(`${tag.path}:${tag.line}: ${tag.name} is ${lines} lines (at most ${limit})`);
}
for (const l of long) console.error(l);
if (long.length) process.exit(1);
console.log(`function-length: no C++ function over ${limit} lines in ${folders.join(', ')}`);
