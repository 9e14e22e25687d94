#!/usr/bin/env bash
# The sample bundle the main command serves and the browser tests load:
#   bash server/make-sample.sh OUT.pwb        (PATCHWAVE_BIN: the native tool, default build/bin/patchwave)
# INTERIM: `patchwave encode` takes semi-regular meshes only until remeshing lands, so the
# npm bunny is first turned into a semi-regular stand-in (server/interim-sphere-sample.mjs:
# a 6-level octahedron projected onto the bunny). Once `encode` takes irregular meshes,
# this encodes the bunny itself.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out=${1:?usage: make-sample.sh OUT.pwb}
bin=${PATCHWAVE_BIN:-$here/../build/bin/patchwave}
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
node "$here/interim-sphere-sample.mjs" "$tmp/sample-sr.obj" --levels 6 >/dev/null
"$bin" encode "$tmp/sample-sr.obj" -o "$out" >/dev/null
echo "$out: $(stat -c %s "$out") bytes"
