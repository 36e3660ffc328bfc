#!/usr/bin/env bash
# Installs a build into a fresh prefix and uses it as another project would: examples/consumer
# through find_package(cogstereo) (its graph, then the bundled weights through StereoRunner),
# the same source through pkg-config, and the Python module from the prefix. Fails on a missing
# file, a build error or a wrong result. Usage: scripts/check_install.sh [BUILD_DIR] (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
libdir=$(dirname "$(find "$prefix" -name cogstereoConfig.cmake -printf '%h')")  # <libdir>/cmake
libdir=$(dirname "$libdir")
for f in include/cogstereo/cogstereo.hpp include/cogstereo/executor.hpp bin/cogstereo; do
  [[ -e "$prefix/$f" ]] || { echo "check_install: $f was not installed" >&2; exit 1; }
done
for f in libcogstereo.a libcogstereo_shaders.a cmake/cogstereo/cogstereoConfigVersion.cmake pkgconfig/cogstereo.pc; do
  [[ -e "$libdir/$f" ]] || { echo "check_install: $libdir/$f was not installed" >&2; exit 1; }
done
[[ ! -e "$prefix/include/cogstereo/eval.hpp" ]] || { echo "check_install: eval.hpp (cogstereo_tools) was installed" >&2; exit 1; }

cmake -S examples/consumer -B "$work/cmake-build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/cmake-build" > "$work/build.log"
"$work/cmake-build/consumer" weights/bundled/cogstereo-demo.safetensors

# shellcheck disable=SC2046  # pkg-config's flags are words
PKG_CONFIG_PATH="$libdir/pkgconfig" g++ -std=c++20 examples/consumer/main.cpp -o "$work/consumer-pc" \
  $(PKG_CONFIG_PATH="$libdir/pkgconfig" pkg-config --cflags --libs cogstereo)
"$work/consumer-pc"

python_dir="$prefix/lib/python3/dist-packages"
if compgen -G "$python_dir/cogstereo.*.so" > /dev/null; then
  (cd "$work" && PYTHONPATH="$python_dir" /usr/bin/python3 -c \
    "import cogstereo; print('check_install: import cogstereo from the prefix:', cogstereo.__file__)")
elif grep -q "COGSTEREO_BUILD_PYTHON:BOOL=ON" "$build/CMakeCache.txt"; then
  echo "check_install: the Python module was built but not installed in $python_dir" >&2; exit 1
fi
echo "check_install: the installed package builds examples/consumer through CMake and pkg-config"
