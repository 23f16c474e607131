#!/usr/bin/env bash
# Make sure dependencies are installed and the build is up to date, then run every test with CTest.
# Exits with CTest's status.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

bash scripts/setup.sh

build_dir="${MERAY_BUILD_DIR:-build}"
# --no-tests=error: an empty test list is a failure, not a silent pass.
exec ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j2
