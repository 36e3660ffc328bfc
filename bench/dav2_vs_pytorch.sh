#!/usr/bin/env bash
# Depth-Anything-V2 on the default Vulkan device (`cogstereo bench model`) beside PyTorch 1.13 CPU
# (bench/dav2_pytorch.py), in one run.
#   bench/dav2_vs_pytorch.sh [--model dav2-vits] [--height 480 --width 640] [--input-size 518] [--reps 3]
#                            (options go to both; later ones win)
# PyTorch gets OpenBLAS through LD_LIBRARY_PATH for this command only (docs/design.md §5).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --bench
[ -x build/cogstereo ] || bash scripts/build.sh
./build/cogstereo bench model --model dav2-vits --reps 3 "$@"
LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread /usr/bin/python3 bench/dav2_pytorch.py --reps 3 "$@"
