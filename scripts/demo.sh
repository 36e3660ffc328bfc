#!/usr/bin/env bash
# The main job on a fresh machine: install what is missing, build, lay out the Middlebury 2014
# Motorcycle pair that python3-skimage ships, and run CogStereo on it (cogstereo demo): the
# disparity PNG and its errors against the ground truth. Options go to cogstereo demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
/usr/bin/python3 weights/tools/sample_motorcycle.py build/samples
./build/cogstereo devices
./build/cogstereo demo "$@"
