#!/usr/bin/env bash
# The main job on a fresh machine: install what is missing, build, run.
# IGEV-Stereo and Depth-Anything-V2 run (cogstereo stereo / mono), but no trained weights ship
# with the project yet and the CogStereo demo on the bundled Motorcycle pair is still to come,
# so this lists the Vulkan devices and runs the built-in graph that checks the runtime against
# its CPU reference, and says so.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
echo "demo: no trained stereo weights are bundled yet, so the stereo demo cannot run; checking the device instead"
./build/cogstereo devices
./build/cogstereo graph-demo "$@"
