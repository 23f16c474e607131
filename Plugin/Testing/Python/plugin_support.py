"""What the plugin's test files share: where the trees are and bin/meray run with ParaView's
environment. Imported by test_paraview.py and test_launcher.py (this interpreter: Debian's VTK
9.1, with the meray package of MERAY_BUILD, whose meray.render.read_png reads their
screenshots), never by the pvbatch scripts."""

import os
import subprocess
from pathlib import Path

SOURCE = Path(os.environ.get("MERAY_SOURCE_DIR", Path(__file__).resolve().parents[3]))
BUILD = Path(os.environ.get("MERAY_BUILD", SOURCE / "build"))
OUT = Path(os.environ.get("MERAY_TEST_OUTPUT", BUILD / "paraview" / "Testing" / "Temporary"))


def run_meray(args, env_vars=None, drop=("PYTHONPATH", "PYTHONHOME"), timeout=600):
    """bin/meray with this process's environment less `drop` (this interpreter's PYTHONPATH
    holds VTK 9.1), plus `env_vars`; the CompletedProcess, text output."""
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env["MERAY_BUILD_DIR"] = str(BUILD)
    env.update(env_vars or {})
    return subprocess.run([str(SOURCE / "bin" / "meray"), *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=timeout)
