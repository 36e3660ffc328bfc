#!/usr/bin/env bash
# The GPU check: on a machine with a GPU and nothing set up, one command that installs what is
# missing, builds, and then on the GPU runs
#   1. cogstereo conformance --quick (the driver suite's selection: every op family and model),
#   2. the op, model and runtime tests (ctest -L "ops|models|runtime") on that device,
#   3. cogstereo bench model for DAv2-S, IGEV and CogStereo-S at 480x640 and 375x1242, in fp32
#      and fp16 (seeded weights, 32 GRU iterations; fp16 also computes the convolutions in fp16
#      where the GPU has shaderFloat16, which the table's precision column says),
# and prints one table: each step's result, and per benchmark the median latency with its range,
# cold and warm compile and device memory. OUT gets the table as markdown (table.md), every
# benchmark's JSON and each step's log.
#
#   bash scripts/gpu_check.sh [OUT]          # OUT defaults to build-gpu-check/report
#
# It refuses to run when the best Vulkan device is a CPU driver (lavapipe, SwiftShader): its
# figures would not be a GPU's. Settings, from the environment:
#   GPU_CHECK_SKIP_SETUP=1   the packages are there already (scripts/setup.sh is not run)
#   GPU_CHECK_BUILD_DIR      where to build (default build-gpu-check/)
#   GPU_CHECK_SIZES          benchmark sizes, HxW separated by spaces (default "480x640 375x1242")
#   GPU_CHECK_MODELS         default "dav2-vits igev cogstereo-vits"
#   GPU_CHECK_ITERS, GPU_CHECK_REPS   GRU iterations (default 32), timed runs (default 5)
#   GPU_CHECK_LABELS         the test families of step 2 (default "ops|models|runtime")
#   GPU_CHECK_ALLOW_CPU=1    run on a CPU driver anyway (how this script is tested on lavapipe)
# The device is the one the commands choose (COGSTEREO_DEVICE picks another).
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-${GPU_CHECK_BUILD_DIR:-build-gpu-check}/report}
mkdir -p "$out"
start=$(date +%s)
sizes=${GPU_CHECK_SIZES:-480x640 375x1242}
models=${GPU_CHECK_MODELS:-dav2-vits igev cogstereo-vits}
iters=${GPU_CHECK_ITERS:-32}
reps=${GPU_CHECK_REPS:-5}
labels=${GPU_CHECK_LABELS:-ops|models|runtime}

fail() { echo "gpu_check: $*" >&2; exit 1; }

build=${GPU_CHECK_BUILD_DIR:-build-gpu-check}
# Without OpenCV: the check runs no command and no test that needs it, and a GPU machine may not
# have it (CMakeLists.txt, COGSTEREO_WITH_OPENCV).
cmake_args=(-DCOGSTEREO_WITH_OPENCV=OFF -DCOGSTEREO_BUILD_PYTHON=OFF)
# The packages: where GPU_CHECK_DEPS holds them (scripts/setup.sh --gpu-deps, for a machine with
# no network), unpacked into the build folder and used before the machine's own; else installed.
deps=${GPU_CHECK_DEPS:-.gpu-deps}
if compgen -G "$deps/*.deb" > /dev/null; then
  mkdir -p "$build" && root=$(cd "$build" && pwd)/deps && rm -rf "$root" && mkdir -p "$root"
  for f in "$deps"/*.deb; do dpkg-deb -x "$f" "$root" || fail "could not unpack $f"; done
  lib=$root/usr/lib/x86_64-linux-gnu  # the packages are Debian's amd64 ones
  export PATH="$root/usr/bin:$PATH" LD_LIBRARY_PATH="$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  export VK_LAYER_PATH="$root/usr/share/vulkan/explicit_layer.d"  # the validation layer the tests enable
  cmake_args+=(-DCMAKE_PREFIX_PATH="$root/usr" -DVulkan_INCLUDE_DIR="$root/usr/include"
               -DVulkan_LIBRARY="$lib/libvulkan.so" -DGLSLANG_VALIDATOR="$root/usr/bin/glslangValidator"
               -DSTB_INCLUDE_DIR="$root/usr/include/stb")
elif [ "${GPU_CHECK_SKIP_SETUP:-0}" != 1 ]; then
  bash scripts/setup.sh > "$out/setup.log" 2>&1 || fail "scripts/setup.sh failed: see $out/setup.log"
fi
command -v cmake > /dev/null && command -v "${CXX:-c++}" > /dev/null ||
  fail "the build needs CMake and a C++20 compiler (${CXX:-c++}) on PATH"
# Ninja where the machine has it (some have no make); a configured folder keeps its generator.
if command -v ninja > /dev/null && [ ! -f "$build/CMakeCache.txt" ]; then cmake_args+=(-G Ninja); fi
# A driver folder mounted where the loader does not look (as container hosts mount NVIDIA's).
if [ -z "${VK_ICD_FILENAMES:-}${VK_DRIVER_FILES:-}" ] &&
   ! compgen -G "/usr/share/vulkan/icd.d/*.json" > /dev/null && ! compgen -G "/etc/vulkan/icd.d/*.json" > /dev/null; then
  icd=$(compgen -G "/usr/local/nvidia/share/vulkan/icd.d/*.json" | head -n 1 || true)
  if [ -n "$icd" ]; then export VK_DRIVER_FILES=$icd; fi
fi
# Only what the check runs, the command and the three test programs, in a build folder of its
# own by default, configured as scripts/build.sh configures build/.
BUILD_DIR=$build TARGETS="cogstereo_cli cogstereo_ops_tests cogstereo_models_tests cogstereo_runtime_tests" \
  bash scripts/build.sh "${cmake_args[@]}" > "$out/build.log" 2>&1 ||
  fail "the build failed: see $out/build.log"
build_s=$(( $(date +%s) - start ))

"$build/cogstereo" devices > "$out/devices.txt" 2>&1 || fail "cogstereo devices failed: $(tail -1 "$out/devices.txt")"
chosen=$(sed -n 's/^commands open \([0-9]*\): \(.*\) (the best usable device)$/\1/p' "$out/devices.txt")
[ -n "$chosen" ] || fail "no usable Vulkan device: $(tail -1 "$out/devices.txt")"
device_line=$(grep -m1 "^$chosen: " "$out/devices.txt")
driver_line=$(grep -A1 -m1 "^$chosen: " "$out/devices.txt" | sed -n '2s/^ *//p')
if [[ "$device_line" == *"(CPU)" ]] && [ "${GPU_CHECK_ALLOW_CPU:-0}" != 1 ]; then
  fail "the best Vulkan device is a CPU driver (${device_line#*: }): no GPU to check (GPU_CHECK_ALLOW_CPU=1 runs anyway)"
fi
export COGSTEREO_DEVICE=${COGSTEREO_DEVICE:-$chosen}

# One step: its exit status and seconds, the log in OUT.
steps=()
step() {
  local name=$1 log=$2; shift 2
  local t0=$(date +%s) status=passed
  "$@" > "$out/$log" 2>&1 || status="FAILED (see $log)"
  steps+=("| $name | $status | $(( $(date +%s) - t0 )) s |")
}
step "conformance --quick" conformance.log "$build/cogstereo" conformance --quick --out "$out/conformance"
step "ctest -L \"$labels\"" ctest.log ctest --test-dir "$build" --output-on-failure -j "$(nproc)" -L "$labels"
benches=()
for size in $sizes; do
  for model in $models; do
    for precision in fp32 fp16; do
      name="$model-$size-$precision"
      rm -f "$out/bench-$name.json"  # an earlier run's must not stand in for a failed one
      step "bench $name" "bench-$name.log" "$build/cogstereo" bench model --model "$model" --height "${size%x*}" \
        --width "${size#*x}" --iters "$iters" --reps "$reps" --precision "$precision" --json "$out/bench-$name.json"
      if [ -f "$out/bench-$name.json" ]; then benches+=("$out/bench-$name.json"); fi
    done
  done
done

{
  echo "GPU check at $(git rev-parse --short HEAD 2>/dev/null || echo '?') on ${device_line#*: }"
  echo "($driver_line), $(date -u +%Y-%m-%d); build ${build_s} s, all $(( $(date +%s) - start )) s"
  echo
  echo "| step | result | time |"
  echo "|---|---|---:|"
  printf '%s\n' "${steps[@]}"
  echo
  echo "Benchmarks: cogstereo bench model, seeded weights, $iters GRU iterations, $reps timed runs after one warm-up."
  echo
  python3 bench/gpu_check_table.py "${benches[@]}"
} > "$out/table.md"
cat "$out/table.md"
! grep -q "FAILED" "$out/table.md"
