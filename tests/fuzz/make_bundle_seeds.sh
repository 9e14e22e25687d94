#!/usr/bin/env bash
# Writes the bundle-index fuzzer's seeds (tests/fuzz/corpus/fuzz_bundle_index): a bundle
# of a level-3 icosahedron with noise, segmented by rule 1 (2 patches, 1 seam: patch
# ids, a seam pair and both record kinds), and its header + index alone; the same with
# an exact tail after the streams, and exact-only (its base is the exact mesh). Run
# after a change to the bundle format, so that the fuzzer starts past the first checks:
#   bash tests/fuzz/make_bundle_seeds.sh [build/bin/patchwave]
set -euo pipefail
cd "$(dirname "$0")/../.."
tool=${1:-build/bin/patchwave}
out=tests/fuzz/corpus/fuzz_bundle_index
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The icosahedron: 12 vertices on three golden rectangles, 20 faces.
t=1.618033988749895
cat > "$tmp/ico.obj" <<OBJ
v -1 $t 0
v 1 $t 0
v -1 -$t 0
v 1 -$t 0
v 0 -1 $t
v 0 1 $t
v 0 -1 -$t
v 0 1 -$t
v $t 0 -1
v $t 0 1
v -$t 0 -1
v -$t 0 1
f 1 12 6
f 1 6 2
f 1 2 8
f 1 8 11
f 1 11 12
f 2 6 10
f 6 12 5
f 12 11 3
f 11 8 7
f 8 2 9
f 4 10 5
f 4 5 3
f 4 3 7
f 4 7 9
f 4 9 10
f 5 10 6
f 3 5 12
f 7 3 11
f 9 7 8
f 10 9 2
OBJ
"$tool" subdivide "$tmp/ico.obj" --levels 3 -o "$tmp/ico3.ply"
"$tool" noise "$tmp/ico3.ply" --amplitude "${AMPLITUDE:-0.01}" --seed "${SEED:-1}" -o "$tmp/noisy.ply"
"$tool" encode "$tmp/noisy.ply" --segment rule1 -o "$out/ico3.pwb"
"$tool" encode "$tmp/noisy.ply" --segment rule1 --exact --bytes 1500 -o "$out/ico3_tail.pwb"
"$tool" encode "$tmp/noisy.ply" --exact -o "$out/ico3_exact_only.pwb"
# Header + index only: the first fetch of a client.
for name in ico3 ico3_tail; do
  size=$(node -e "const b=require('fs').readFileSync(process.argv[1]); console.log(32 + b.readUInt32LE(12))" "$out/$name.pwb")
  head -c "$size" "$out/$name.pwb" > "$out/${name}_index.bin"
done
"$tool" info "$out/ico3.pwb" | head -4
