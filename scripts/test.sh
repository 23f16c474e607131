#!/usr/bin/env bash
# Make sure dependencies are installed and the build is up to date, then run every test with CTest.
# Exits with CTest's status.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

bash scripts/setup.sh

build_dir="${MERAY_BUILD_DIR:-build}"
# Whether pip's-VTK jobs (scripts/test_pip_vtk.sh, scripts/test_wheel.sh) could run here: they
# need the wheel SDK next to the repository. Said only, not run yet.
if [ -f "$root/../shared/vtk-sdk/vtk-sdk-9.7.0-cp311-linux_x86_64.tar.xz" ]; then
  echo "test.sh: the VTK 9.7.0 wheel SDK is next to the repository (../shared/vtk-sdk)"
else
  echo "test.sh: no VTK wheel SDK next to the repository (../shared/vtk-sdk)"
fi
# --no-tests=error: an empty test list is a failure, not a silent pass.
exec ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j2
