#!/usr/bin/env bash
# Depth-Anything-V2 on the default Vulkan device beside PyTorch 1.13 CPU, in one run.
#   bench/dav2_vs_pytorch.sh [--model dav2-vits] [--reps 3] ...   (options go to both)
# PyTorch gets OpenBLAS through LD_LIBRARY_PATH for this command only (docs/design.md §5).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --bench
[ -x build/bench/cogstereo-bench-dav2 ] || bash scripts/build.sh
./build/bench/cogstereo-bench-dav2 "$@"
LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread /usr/bin/python3 bench/dav2_pytorch.py "$@"
