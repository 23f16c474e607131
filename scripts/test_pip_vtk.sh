#!/usr/bin/env bash
# Builds meray against pip's VTK wheel and runs the whole suite on it:
#   bash scripts/test_pip_vtk.sh [VERSION]        (VERSION 9.5.0 or 9.7.0; default 9.7.0)
# A venv with vtk==VERSION (and the tests' numpy, pytest, matplotlib, meshio, h5py, pyvista) from PyPI, the
# wheel SDK of the same version (vtk-sdk-VERSION-cp311-linux_x86_64.tar.xz, looked for in
# $MERAY_VTK_SDK_DIR, then third_party/vtk-sdk, then ../shared/vtk-sdk), a build tree
# build-vtkVERSION configured against them, then ctest in it. Exits with CTest's status. The venv
# lives outside the repository (${XDG_CACHE_HOME:-~/.cache}/meray): CMake leaves link
# directories inside the project out of the install tree's RPATH, and the installed library
# must find the wheel's.
# Needs scripts/setup.sh's Debian packages first (compilers, CGAL, TetGen, Xvfb).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
version="${1:-9.7.0}"
archive="vtk-sdk-${version}-cp311-linux_x86_64.tar.xz"
# shellcheck source=vtk_sdk.sh
source "$root/scripts/vtk_sdk.sh"
sdk_dir="$(vtk_sdk_dir "$version")"

work="$root/build-vtk$version"
venv="${XDG_CACHE_HOME:-$HOME/.cache}/meray/venv-vtk$version"
mkdir -p "$work"
if [ ! -x "$venv/bin/python" ]; then
  mkdir -p "$(dirname "$venv")"
  /usr/bin/python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q "vtk==$version" numpy pytest matplotlib meshio h5py pyvista
if [ ! -d "$work/sdk/vtk-sdk-${version}-cp311-linux_x86_64" ]; then
  mkdir -p "$work/sdk"
  tar -C "$work/sdk" -xJf "$sdk_dir/$archive"
fi
vtk_dir="$work/sdk/vtk-sdk-${version}-cp311-linux_x86_64/vtk-${version}.data/headers/cmake"
cmake -G Ninja -S "$root" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
  -DVTK_DIR="$vtk_dir" -DPython3_EXECUTABLE="$venv/bin/python" \
  -DMERAY_REQUIRE_CGAL=ON -DMERAY_REQUIRE_TETGEN=ON > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log"
exec ctest --test-dir "$work/build" --output-on-failure --no-tests=error -j2
