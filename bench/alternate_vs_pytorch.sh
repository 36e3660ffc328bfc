#!/usr/bin/env bash
# A network on the default Vulkan device beside PyTorch 1.13 CPU, alternated round by round so
# that the machine's drift reaches both sides alike: each round runs `cogstereo bench model`,
# then the PyTorch script, each with one warm-up first. Report the per-round figures as ranges.
#   bench/alternate_vs_pytorch.sh ROUNDS MODEL [--reps N] [--height 480 --width 640] [--iters 32]
#     MODEL: igev, raft-stereo, raft-stereo-realtime, cogstereo-vits|vitb|vitl
#     (bench/stereo_pytorch.py) or dav2-vits|vitb|vitl
#     (bench/dav2_pytorch.py); the options go to both sides (default --reps 1).
# PyTorch gets OpenBLAS through LD_LIBRARY_PATH for this command only (docs/design.md §5).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: $0 ROUNDS MODEL [options for both sides]" >&2; exit 2; }
rounds=$1 model=$2
shift 2
case "$model" in
  dav2-*) pytorch=bench/dav2_pytorch.py ;;
  *) pytorch=bench/stereo_pytorch.py ;;
esac
bash scripts/setup.sh --bench
[ -x build/cogstereo ] || bash scripts/build.sh
for ((round = 1; round <= rounds; ++round)); do
  echo "round $round of $rounds"
  ./build/cogstereo bench model --model "$model" --reps 1 --warmup 1 "$@" | grep -E '^latency'
  LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread /usr/bin/python3 "$pytorch" --model "$model" --reps 1 "$@" |
    grep -E 'median'
done
