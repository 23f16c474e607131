"""What the plugin's test files share: where the trees are and bin/meray run with ParaView's
environment. Imported by test_paraview.py and test_launcher.py (this interpreter: Debian's VTK
9.1, with the meray package of MERAY_BUILD, whose meray.render.read_png reads their
screenshots), never by the pvbatch scripts."""

import os
import subprocess
import sys
from pathlib import Path

SOURCE = Path(os.environ.get("MERAY_SOURCE_DIR", Path(__file__).resolve().parents[3]))
BUILD = Path(os.environ.get("MERAY_BUILD", SOURCE / "build"))
OUT = Path(os.environ.get("MERAY_TEST_OUTPUT", BUILD / "paraview" / "Testing" / "Temporary"))


# What VTK's X window prints when the X server refuses it a connection before anything of
# the plugin runs (then aborts), a fault of the virtual display: 3 of about 40 test runs
# failed so on 2026-12-24, on a loaded machine (../shared/PARAVIEW.md: "one MPI run in ~13").
X_REFUSED = "bad X server connection"
X_ATTEMPTS = 3


def run_meray(args, env_vars=None, drop=("PYTHONPATH", "PYTHONHOME"), timeout=600):
    """bin/meray with this process's environment less `drop` (this interpreter's PYTHONPATH
    holds VTK 9.1), plus `env_vars`; the CompletedProcess, text output. A run the X server
    refused a connection is run again (up to X_ATTEMPTS in all), said on stderr."""
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env["MERAY_BUILD_DIR"] = str(BUILD)
    env.update(env_vars or {})
    for attempt in range(1, X_ATTEMPTS + 1):
        result = subprocess.run([str(SOURCE / "bin" / "meray"), *map(str, args)], env=env,
                                capture_output=True, text=True, timeout=timeout)
        if result.returncode == 0 or X_REFUSED not in result.stderr or attempt == X_ATTEMPTS:
            return result
        print(f"bin/meray {args[0]}: {X_REFUSED} (attempt {attempt} of {X_ATTEMPTS}), "
              "run again", file=sys.stderr)
