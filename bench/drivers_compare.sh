#!/usr/bin/env bash
# The product's commands on lavapipe and on SwiftShader, one after the other, with the largest
# difference between their outputs and whether SwiftShader repeats its own bits:
#   bench/drivers_compare.sh [--quick]
# DAv2-S (`cogstereo mono`) on the Motorcycle left image and IGEV-Stereo (`cogstereo stereo`) on
# the pair at half size, on seeded weights of the public configurations (written from the
# goldens' key lists by tests/tools/seeded_weights), then `cogstereo demo`. --quick: DAv2 at
# input size 266, IGEV with 2 iterations, no demo (minutes instead of half an hour on
# SwiftShader). Single runs: a check that each runs and agrees, not a speed comparison (the
# benchmarks are that).
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
[ "${1:-}" = "--quick" ] && quick=1
[ -x build/tests/seeded_weights ] || bash scripts/build.sh
icd=$(bash scripts/swiftshader.sh)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pair=build/samples/motorcycle
build/tests/seeded_weights tests/data/dav2-vits_60x80.safetensors dav2 1 "$work/dav2-vits.safetensors"
build/tests/seeded_weights tests/data/igev_64x96.safetensors igev 1 "$work/igev.safetensors"
/usr/bin/python3 -c "
import cv2, sys
for n in ('im0', 'im1'):
    im = cv2.imread('$pair/' + n + '.png')
    cv2.imwrite('$work/' + n + '_half.png', cv2.resize(im, (im.shape[1] // 2, im.shape[0] // 2), interpolation=cv2.INTER_AREA))
"
input_size=518 iters=32
[ $quick = 1 ] && input_size=266 iters=2

# run DRIVER TAG COMMAND...: the command's inference time and its output file work/TAG.DRIVER.pfm
run() {
  local driver=$1 tag=$2
  shift 2
  local env=(env -u VK_ICD_FILENAMES)
  [ "$driver" = lavapipe ] || env=(env VK_ICD_FILENAMES="$icd")
  "${env[@]}" build/cogstereo "$@" --out "$work/$tag.$driver.pfm" 2>&1 | grep -o "inference [0-9]* ms" || true
}
compare() { /usr/bin/python3 bench/pfm_compare.py "$work/$1.pfm" "$work/$2.pfm"; }

check() {
  local tag=$1
  shift
  echo "== $tag"
  echo "lavapipe:       $(run lavapipe "$tag" "$@")"
  echo "SwiftShader:    $(run swiftshader "$tag" "$@")"
  mv "$work/$tag.swiftshader.pfm" "$work/$tag.first.pfm"
  echo "SwiftShader again: $(run swiftshader "$tag" "$@")"
  echo "SwiftShader against lavapipe: $(compare "$tag.first" "$tag.lavapipe")"
  echo "SwiftShader's two runs: $(compare "$tag.first" "$tag.swiftshader")"
}
check "dav2-vits-input-$input_size" mono --image "$pair/im0.png" --weights "$work/dav2-vits.safetensors" \
  --input-size $input_size
check "igev-half-$iters-iterations" stereo --left "$work/im0_half.png" --right "$work/im1_half.png" \
  --weights "$work/igev.safetensors" --iters $iters
if [ $quick = 0 ]; then
  for driver in lavapipe swiftshader; do
    echo "== demo on $driver"
    env=(env -u VK_ICD_FILENAMES)
    [ "$driver" = lavapipe ] || env=(env VK_ICD_FILENAMES="$icd")
    "${env[@]}" build/cogstereo demo --out "$work/demo.$driver.png" | grep -E "^demo: cogstereo|^motorcycle" | head -2
  done
fi
