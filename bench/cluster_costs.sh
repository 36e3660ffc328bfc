#!/usr/bin/env bash
# The per-task and per-pair costs docs/cluster.md extrapolates from: `cogstereo stereo` batch
# mode over 1 and over 4 copies of the Motorcycle pair (python3-skimage's, 741x500) with the
# bundled model, first with empty pipeline and shader caches (cold), then alternating 1 and 4
# pairs with them warm. Per run: load+compile and inference as the command reports them, and the
# rest of the wall time (context, weights file, image decode, output writes); (rest of 4 - rest
# of 1) / 3 is the decode and writes of one pair.
#   bench/cluster_costs.sh [ROUNDS] [ITERS]     (defaults 2 and 1)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds="${1:-2}" iters="${2:-1}"
[ -x build/cogstereo ] || bash scripts/build.sh
data=/usr/lib/python3/dist-packages/skimage/data
work="$(mktemp -d /tmp/cogstereo_cluster_costs.XXXXXX)"
trap 'rm -rf "$work"' EXIT
for n in 1 4; do
  mkdir -p "$work/l$n" "$work/r$n"
  for ((i = 0; i < n; ++i)); do
    cp "$data/motorcycle_left.png" "$work/l$n/p$i.png"
    cp "$data/motorcycle_right.png" "$work/r$n/p$i.png"
  done
done
run() {  # label, pairs
  rm -rf "$work/out" && mkdir -p "$work/out"
  local start line wall compile inference
  start=$(date +%s%N)
  line=$(COGSTEREO_CACHE_DIR="$work/cache" MESA_SHADER_CACHE_DIR="$work/mesa" ./build/cogstereo stereo \
    --weights weights/bundled/cogstereo-demo.safetensors --left-dir "$work/l$2" --right-dir "$work/r$2" \
    --out "$work/out" --png "$work/out" --iters "$iters" 2>&1 | tail -n 1)
  wall=$((($(date +%s%N) - start) / 1000000))
  read -r compile inference < <(sed -n 's/.*load+compile \([0-9]*\) ms, inference \([0-9]*\) ms.*/\1 \2/p' <<< "$line")
  echo "$1, $2 pair(s): wall $wall ms, load+compile $compile ms, inference $inference ms, rest $((wall - compile - inference)) ms"
}
run cold 4
for ((round = 1; round <= rounds; ++round)); do
  run warm 1
  run warm 4
done
