#!/usr/bin/env bash
# The sample bundle the main command serves and the browser tests load: the built-in
# bunny (npm `bunny`, server/sample.mjs), remeshed and encoded by `patchwave encode`: a
# 200-face base (under a kilobyte) and 4 levels, segmented into patches with seams.
#   bash server/make-sample.sh OUT.pwb     (PATCHWAVE_BIN: the native tool, default build/bin/patchwave)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out=${1:?usage: make-sample.sh OUT.pwb}
bin=${PATCHWAVE_BIN:-$here/../build/bin/patchwave}
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
node "$here/sample.mjs" "$tmp/bunny.obj" >/dev/null
# Segmented into patches (encode's default, rule 1): patch and seam streams to stream.
# Without the exact tail: the remesh of this small bunny reaches 75 dB, below the 80 dB
# target, and on its own the encoder would make the bundle exact-only (Draco alone is
# smaller than the streams there), which is not what the sample shows.
# Patches of 8 base faces at least: the sample shows view-dependent streaming, which a
# mesh this small does not get by default (encode keeps 16,384 finest faces a patch).
# Without the remesh's least-squares fit: it gains this bunny only 0.6 dB (75.7 against
# 75.1) but changes its segmentation to one patch under most of the default view, which
# that view then fetches whole (99 % of the bundle), so zooming in has nothing to show.
"$bin" encode "$tmp/bunny.obj" -o "$out" --base-faces 200 --levels 4 --no-exact --min-patch-faces 8 --no-fit >/dev/null
echo "$out: $(stat -c %s "$out") bytes"
