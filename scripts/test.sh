#!/usr/bin/env bash
# Make sure dependencies are installed and the build is up to date, then run every test: CTest on
# the Debian build, then the suite against pip's VTK wheel and meray's own wheel in a clean venv.
# Exits non-zero when any test failed.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

bash scripts/setup.sh

build_dir="${MERAY_BUILD_DIR:-build}"
# --no-tests=error: an empty test list is a failure, not a silent pass.
status=0
ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j2 || status=$?

# The same suite against pip's newest VTK wheel this repository has an SDK for (9.7.0, in
# third_party/vtk-sdk), then meray's own wheel in a clean venv: PyPI gives vtk and the tests'
# packages.
for job in "scripts/test_pip_vtk.sh 9.7.0" "scripts/test_wheel.sh"; do
  start=$SECONDS
  echo "test.sh: $job"
  # shellcheck disable=SC2086
  bash $job || { echo "test.sh: $job failed" >&2; status=1; }
  echo "test.sh: $job took $((SECONDS - start)) s"
done
exit $status
