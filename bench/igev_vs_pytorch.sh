#!/usr/bin/env bash
# IGEV-Stereo on the default Vulkan device beside PyTorch 1.13 CPU, in one run.
#   bench/igev_vs_pytorch.sh [--height 480 --width 640] [--iters 32] [--reps 1]   (options go to both)
# PyTorch gets OpenBLAS through LD_LIBRARY_PATH for this command only (../shared/design.md §5).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --bench
[ -x build/bench/cogstereo-bench-igev ] || bash scripts/build.sh
./build/bench/cogstereo-bench-igev "$@"
LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread /usr/bin/python3 bench/igev_pytorch.py "$@"
