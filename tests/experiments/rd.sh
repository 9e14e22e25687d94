#!/usr/bin/env bash
# Rate-distortion of the global chain (--segment none) against patch coding (rule 1,
# rule 2, rule 1 with the adaptive filter choice) on semi-regular meshes: each bundle is
# encoded whole once, then decoded at N bytes in the encoder's rate-distortion order
# (`decode --bytes`, N = bpv x input vertices / 8, header, index and base included) and
# measured against the input with `patchwave metric` (PSNR of the symmetric RMS distance).
#   bash tests/experiments/rd.sh [MESH.ply ...]     (default: three shared meshes)
# Prints a Markdown table; writes bundles and decodes to build/experiments/rd/.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${PATCHWAVE_BIN:-build/bin/patchwave}
out=build/experiments/rd
mkdir -p "$out"
meshes=("$@")
if [ ${#meshes[@]} -eq 0 ]; then
  meshes=(../shared/data/bunny_sgim_sr7.ply ../shared/data/elephant_sr2.ply ../shared/data/bunny_open_sr3.ply)
fi
rates=(${PATCHWAVE_RATES:-0.25 0.5 1 2 4 8})
echo "| mesh | chain | patches | seams | $(printf '%s bpv | ' "${rates[@]}")full (bpv, dB) |"
echo "|---|---|---:|---:|$(printf -- '---:|%.0s' "${rates[@]}")---:|"
for mesh in "${meshes[@]}"; do
  name=$(basename "$mesh" .ply)
  vertices=$("$bin" info "$mesh" --json | node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>console.log(JSON.parse(s).vertices))')
  for chain in none rule1 rule2 rule1-adaptive; do
    bundle="$out/$name-$chain.pwb"
    case $chain in
      rule1-adaptive) "$bin" encode "$mesh" -o "$bundle" --segment rule1 --adaptive >"$out/$name-$chain.log" ;;
      *) "$bin" encode "$mesh" -o "$bundle" --segment "$chain" >"$out/$name-$chain.log" ;;
    esac
    info=$("$bin" info "$bundle" --json)
    patches=$(echo "$info" | node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>console.log(JSON.parse(s).patches.length))')
    seams=$(echo "$info" | node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>console.log(JSON.parse(s).seams.length))')
    size=$(stat -c %s "$bundle")
    row="| $name | $chain | $patches | $seams |"
    for r in "${rates[@]}" full; do
      if [ "$r" = full ]; then bytes=$size; else bytes=$(node -e "console.log(Math.floor($r*$vertices/8))"); fi
      decoded="$out/$name-$chain-$r.ply"
      if "$bin" decode "$bundle" -o "$decoded" --bytes "$bytes" >/dev/null 2>&1; then
        psnr=$("$bin" metric "$mesh" "$decoded" --json | node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>console.log(JSON.parse(s).psnr.toFixed(2)))')
      else
        psnr="(base > budget)"
      fi
      if [ "$r" = full ]; then row="$row $(node -e "console.log((8*$size/$vertices).toFixed(2))") bpv, $psnr |"; else row="$row $psnr |"; fi
    done
    echo "$row"
  done
done
