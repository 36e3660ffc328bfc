#!/usr/bin/env bash
# Every test on a fresh machine: install what is missing, check the C++ formatting, build with GCC
# and run the whole ctest suite with the validation layer's synchronization checks on (a missing
# barrier, which lavapipe's in-order execution hides, fails the test that records it), run the op and model tests again under the mobile device profile
# (lavapipe planning GPU kernels within a phone's limits: 65536-texel buffers, 16 KiB shared
# memory, 128 invocations), then build everything again with Clang and run its C++ tests (the
# Python tests do not depend on the compiler). Both builds treat warnings as errors, so a
# construct one compiler rejects or warns about cannot land.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/check_format.sh
CXX=g++ bash scripts/build.sh -DCOGSTEREO_WERROR=ON
COGSTEREO_VALIDATION=sync ctest --test-dir build --output-on-failure -j "$(nproc)"
COGSTEREO_DEVICE_PROFILE=mobile ctest --test-dir build --output-on-failure -j "$(nproc)" -L "ops|models"
CXX=clang++ BUILD_DIR=build-clang bash scripts/build.sh -DCOGSTEREO_WERROR=ON
ctest --test-dir build-clang --output-on-failure -j "$(nproc)" --label-exclude python
