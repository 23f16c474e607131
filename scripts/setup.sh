#!/usr/bin/env bash
# Install the Debian packages meray needs (only the missing ones), then configure (once) and build
# with CMake + Ninja (Release) in build/ (or $MERAY_BUILD_DIR, relative to the repo root).
# Then the same for the ParaView plugin (Plugin/) in <build>/paraview, unless MERAY_WITH_PARAVIEW=0.
# Idempotent: prints nothing when nothing had to be done, one summary line when something was done,
# and the tail of the relevant log (exit status non-zero) when a step fails.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
build_dir="${MERAY_BUILD_DIR:-build}"
case "$build_dir" in
  /*) ;;
  *) build_dir="$root/$build_dir" ;;
esac

packages=(
  libvtk9-dev python3-vtk9 vtk9 python3-numpy
  libcgal-dev libgmp-dev libmpfr-dev libtet1.5-dev tetgen
  xvfb xauth x11-apps xdotool cmake ninja-build g++
  python3-pytest python3-matplotlib python3-meshio python3-h5py python3-netcdf4 python3-venv
)

log_dir="$build_dir/setup-logs"
did=()

fail() { # $1 = what failed, $2 = log file
  echo "setup.sh: $1 failed (log: $2); last lines:" >&2
  tail -n 60 "$2" >&2 || true
  exit 1
}

# 1. Packages: dpkg status "installed" for each (dpkg -s alone also succeeds for removed-but-configured ones).
missing=()
for p in "${packages[@]}"; do
  if [ "$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)" != "installed" ]; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=()
  [ "$(id -u)" -eq 0 ] || sudo=(sudo)
  mkdir -p "$log_dir"
  log="$log_dir/apt.log"
  # Lock::Timeout: wait for another apt/dpkg run to finish instead of failing at once.
  if ! { "${sudo[@]}" apt-get -o DPkg::Lock::Timeout=600 update -qq &&
         "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 \
           install -y -qq "${missing[@]}"; } >"$log" 2>&1; then
    fail "apt-get install ${missing[*]}" "$log"
  fi
  did+=("installed ${missing[*]}")
fi

# 2. Configure once; later builds re-run CMake by themselves when CMakeLists.txt files change.
# The REQUIRE options: a machine without CGAL or TetGen must not silently skip test code
# (a tree configured before they existed is configured again once).
if [ ! -f "$build_dir/build.ninja" ] ||
   ! grep -q '^MERAY_REQUIRE_TETGEN:BOOL=ON' "$build_dir/CMakeCache.txt" 2>/dev/null; then
  mkdir -p "$log_dir"
  log="$log_dir/configure.log"
  if ! cmake -S "$root" -B "$build_dir" -G Ninja \
      -DCMAKE_BUILD_TYPE=Release \
      -DPython3_EXECUTABLE=/usr/bin/python3 \
      -DMERAY_REQUIRE_CGAL=ON -DMERAY_REQUIRE_TETGEN=ON >"$log" 2>&1; then
    fail "cmake configure" "$log"
  fi
  did+=("configured $build_dir")
fi

# 3. Build (a no-op build stays silent).
mkdir -p "$log_dir"
log="$log_dir/build.log"
if ! cmake --build "$build_dir" >"$log" 2>&1; then
  fail "build" "$log"
fi
if ! grep -q "ninja: no work to do" "$log"; then
  did+=("built $build_dir")
fi

# 4. ParaView plugin (Plugin/), skipped with MERAY_WITH_PARAVIEW=0 (the VTK module needs none of it).
#    --no-install-recommends: paraview recommends python3-paraview, which conflicts with python3-vtk9
#    (apt would remove the VTK 9.1 Python and libvtk9-dev). python3-paraview is unpacked into a
#    private prefix instead, for the plugin's CMake configure and for pvbatch (bin/meray pvbatch).
if [ "${MERAY_WITH_PARAVIEW:-1}" != 0 ]; then
  pv_packages=(paraview paraview-dev openmpi-bin)
  pv_missing=()
  for p in "${pv_packages[@]}"; do
    if [ "$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)" != "installed" ]; then
      pv_missing+=("$p")
    fi
  done
  sudo=()
  [ "$(id -u)" -eq 0 ] || sudo=(sudo)
  mkdir -p "$log_dir"
  if [ ${#pv_missing[@]} -gt 0 ]; then
    log="$log_dir/apt-paraview.log"
    if ! { "${sudo[@]}" apt-get -o DPkg::Lock::Timeout=600 update -qq &&
           "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 \
             install -y -qq --no-install-recommends "${pv_missing[@]}"; } >"$log" 2>&1; then
      fail "apt-get install ${pv_missing[*]}" "$log"
    fi
    did+=("installed ${pv_missing[*]}")
  fi
  pv_version="$(dpkg-query -W -f='${Version}' paraview)"
  pv_prefix="$build_dir/paraview-python"
  if [ "$(cat "$pv_prefix/.version" 2>/dev/null || true)" != "$pv_version" ]; then
    log="$log_dir/paraview-python.log"
    rm -rf "$pv_prefix" "$build_dir/paraview-deb"
    mkdir -p "$build_dir/paraview-deb"
    # apt-get download writes into the current directory; the _apt user may not read it (a warning).
    if ! { (cd "$build_dir/paraview-deb" && apt-get download -qq "python3-paraview=$pv_version") &&
           dpkg -x "$build_dir"/paraview-deb/python3-paraview_*.deb "$pv_prefix" &&
           echo "$pv_version" >"$pv_prefix/.version"; } >"$log" 2>&1; then
      fail "unpacking python3-paraview into $pv_prefix" "$log"
    fi
    rm -rf "$build_dir/paraview-deb"
    did+=("unpacked python3-paraview $pv_version into $pv_prefix")
  fi
  pv_build="$build_dir/paraview"
  if [ ! -f "$pv_build/build.ninja" ]; then
    log="$log_dir/configure-paraview.log"
    if ! cmake -S "$root/Plugin" -B "$pv_build" -G Ninja \
        -DCMAKE_BUILD_TYPE=Release \
        -DMERAY_PARAVIEW_PREFIX="$pv_prefix" >"$log" 2>&1; then
      fail "cmake configure of the ParaView plugin" "$log"
    fi
    did+=("configured $pv_build")
  fi
  log="$log_dir/build-paraview.log"
  if ! cmake --build "$pv_build" >"$log" 2>&1; then
    fail "build of the ParaView plugin" "$log"
  fi
  if ! grep -q "ninja: no work to do" "$log"; then
    did+=("built $pv_build")
  fi
fi

if [ ${#did[@]} -gt 0 ]; then
  summary="${did[0]}"
  for d in "${did[@]:1}"; do summary+="; $d"; done
  echo "setup.sh: ok: $summary"
fi
