#!/usr/bin/env bash
# Prints the SHA-256 of every model output a change must not alter, one line each: the sample
# graph, Winograd and LU-KSS graphs, Depth-Anything-V2, IGEV-Stereo and CogStereo on seeded
# weights made from each golden's key list (tests/data), and `cogstereo stereo` with the bundled
# weights on the Motorcycle pair. A refactor that claims to keep every bit runs this at the
# commit before and after it and diffs the two lists (docs/CONTRIBUTING.md).
#   scripts/output_digests.sh [BUILD_DIR]   (default build/, built with its tests; the pair
#                                            is the one scripts/demo.sh lays out)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

digest() { echo "$(sha256sum < "$work/out" | cut -c1-64)  $1"; }

for mode in "" --winograd --lukss; do
  "$build/tests/graph_digest" "$work/out" $mode
  digest "graph_digest ${mode:-sample}"
done
for golden in dav2-tiny_56x84:dav2 dav2-vits_60x80:dav2 igev-tiny_64x96:igev igev_64x96:igev \
              cogstereo-tiny_64x96:cogstereo cogstereo-tiny-dpt_64x96:cogstereo; do
  name=${golden%%:*} family=${golden##*:}
  "$build/tests/seeded_weights" "tests/data/$name.safetensors" "$family" 13 "$work/weights"
  "$build/tests/graph_digest" "$work/out" "--$family" "$work/weights"
  digest "graph_digest --$family on $name's keys"
done
pair="$build/samples/motorcycle"
"$build/cogstereo" stereo --weights weights/bundled/cogstereo-demo.safetensors --left "$pair/im0.png" \
  --right "$pair/im1.png" --out "$work/disp.pfm" --uncertainty "$work/unc.pfm" 2>"$work/log" ||
  { cat "$work/log" >&2; exit 1; }
cp "$work/disp.pfm" "$work/out" && digest "cogstereo stereo: Motorcycle disparity"
cp "$work/unc.pfm" "$work/out" && digest "cogstereo stereo: Motorcycle uncertainty"
