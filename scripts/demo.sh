#!/usr/bin/env bash
# The main job on a fresh machine: install what is missing, build, run.
# The stereo and depth models are not built yet (issues 4-6), so this lists the Vulkan
# devices and runs the built-in graph that checks the runtime against its CPU reference.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/cogstereo devices
./build/cogstereo graph-demo "$@"
