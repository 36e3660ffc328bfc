#!/usr/bin/env bash
# Configures and builds CogStereo-VK in build/ (Release by default).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}"
cmake --build build -j "$(nproc)"
