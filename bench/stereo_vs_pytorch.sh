#!/usr/bin/env bash
# A stereo network on the default Vulkan device (`cogstereo bench model`) beside PyTorch 1.13 CPU
# (bench/stereo_pytorch.py), in one run, on the same seeded weights' configuration and pixels.
#   bench/stereo_vs_pytorch.sh [--model igev|raft-stereo|raft-stereo-realtime|cogstereo-vits|...] [--height 480 --width 640]
#                              [--iters 32] [--reps 3]   (options go to both; later ones win)
# PyTorch gets OpenBLAS through LD_LIBRARY_PATH for this command only (docs/design.md §5).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --bench
[ -x build/cogstereo ] || bash scripts/build.sh
./build/cogstereo bench model --reps 3 "$@"
LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread /usr/bin/python3 bench/stereo_pytorch.py --reps 3 "$@"
