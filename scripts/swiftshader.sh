#!/usr/bin/env bash
# Puts SwiftShader, Google's CPU Vulkan driver, in .drivers/swiftshader/ (ignored by git): the
# driver library and its ICD file from Debian's chromium-common package, unpacked, not installed
# (the library needs only libc, libm and libgcc; docs/drivers.md). Prints the ICD file's path.
# Use it beside lavapipe with VK_ADD_DRIVER_FILES=<that path> and --device swiftshader, or alone
# with VK_ICD_FILENAMES=<that path>.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="$PWD/.drivers/swiftshader"
icd="$dir/vk_swiftshader_icd.json"
if [ ! -f "$icd" ] || [ ! -f "$dir/libvk_swiftshader.so" ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  # Package lists may be missing on a machine that had everything else installed: refresh once.
  if ! (cd "$work" && apt-get download -qq chromium-common 2>/dev/null); then
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
    $SUDO apt-get update -qq
    (cd "$work" && apt-get download -qq chromium-common) ||
      { echo "swiftshader: apt-get download chromium-common failed" >&2; exit 1; }
  fi
  dpkg -x "$work"/chromium-common_*.deb "$work/unpacked"
  mkdir -p "$dir"
  cp "$work/unpacked/usr/lib/chromium/libvk_swiftshader.so" "$dir/"
  # The package's ICD names the library relative to itself ("./libvk_swiftshader.so"), which
  # the loader resolves against the ICD file's folder.
  cp "$work/unpacked/usr/lib/chromium/vk_swiftshader_icd.json" "$icd"
fi
echo "$icd"
