#!/usr/bin/env bash
# Every test on a fresh machine: install what is missing, build, run the ctest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
