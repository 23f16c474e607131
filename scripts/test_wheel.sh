#!/usr/bin/env bash
# Builds meray's wheel for pip's vtk (pyproject.toml: scikit-build-core, vtk==9.7.0), installs
# it into a clean venv with nothing but what it depends on, and checks that `meray render` there
# writes the same PNG, byte for byte, as this checkout's Debian build (build/):
#   bash scripts/test_wheel.sh
# The wheel SDK vtk-sdk-9.7.0-cp311-linux_x86_64.tar.xz comes from $MERAY_VTK_SDK_DIR,
# third_party/vtk-sdk or ../shared/vtk-sdk; PyPI gives scikit-build-core, vtk and numpy. Exits
# non-zero on a difference.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
version=9.7.0
archive="vtk-sdk-${version}-cp311-linux_x86_64.tar.xz"
# shellcheck source=vtk_sdk.sh
source "$root/scripts/vtk_sdk.sh"
sdk_dir="$(vtk_sdk_dir "$version")"
work="${XDG_CACHE_HOME:-$HOME/.cache}/meray/wheel"
rm -rf "$work"
mkdir -p "$work/sdk" "$work/dist"
tar -C "$work/sdk" -xJf "$sdk_dir/$archive"
/usr/bin/python3 -m venv "$work/build-venv"
"$work/build-venv/bin/python" -m pip install -q --upgrade pip
VTK_DIR="$work/sdk/vtk-sdk-${version}-cp311-linux_x86_64/vtk-${version}.data/headers/cmake" \
  "$work/build-venv/bin/python" -m pip wheel -q "$root" -w "$work/dist" --no-deps
wheel="$(ls "$work/dist"/meray-*.whl)"
echo "built: $wheel ($(du -h "$wheel" | cut -f1))"
/usr/bin/python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install -q "$wheel"
(cd "$work" && env -u PYTHONPATH -u MERAY_DATA "$work/venv/bin/meray" render --size 256x256 \
  -o "$work/wheel.png" > /dev/null)
MERAY_BUILD_DIR="${MERAY_BUILD_DIR:-build}" "$root/bin/meray" render --size 256x256 \
  -o "$work/debian.png" > /dev/null
if cmp -s "$work/wheel.png" "$work/debian.png"; then
  echo "the wheel's meray render equals the Debian build's, byte for byte"
else
  echo "test_wheel.sh: the wheel's image differs from the Debian build's" >&2
  exit 1
fi
