#!/usr/bin/env bash
# A stereo network on the default Vulkan device beside PyTorch 1.13 CPU, in one run.
#   bench/stereo_vs_pytorch.sh [--model igev|cogstereo-vits|cogstereo-vitb|cogstereo-vitl] [--height 480 --width 640]
#                              [--iters 32] [--reps 1]   (options go to both)
# PyTorch gets OpenBLAS through LD_LIBRARY_PATH for this command only (docs/design.md §5).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --bench
[ -x build/bench/cogstereo-bench-stereo ] || bash scripts/build.sh
./build/bench/cogstereo-bench-stereo "$@"
LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread /usr/bin/python3 bench/stereo_pytorch.py "$@"
