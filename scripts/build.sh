#!/usr/bin/env bash
# Configures and builds CogStereo-VK (Release by default).
#   BUILD_DIR   where to build (default build/)
#   CXX         the C++ compiler (default: CMake's choice, g++ on Debian)
#   TARGETS     what to build, space-separated (default: everything)
# Further arguments go to CMake's configure step, e.g. -DCOGSTEREO_WERROR=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" "$@"
read -r -a targets <<< "${TARGETS:-all}"
cmake --build "$build_dir" -j "$(nproc)" --target "${targets[@]}"
