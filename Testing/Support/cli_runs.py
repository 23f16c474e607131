"""bin/meray as a user runs it, and what a clean failure of it looks like: the command-line
tests of several files (test_cli, test_cli_tools, test_file_fuzz, test_data) share them, so
that each runs the launcher the same way and holds it to one rule for errors.
"""

import os
import subprocess

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
LAUNCHER = os.path.join(ROOT, "bin", "meray")
DATA = os.environ.get("MERAY_DATA") or os.path.join(ROOT, "Data")


def run(*args, cwd=None, build=None, timeout=300):
    """Runs bin/meray with no DISPLAY; returns the CompletedProcess (text output)."""
    env = dict(os.environ)
    build = build or os.environ.get("MERAY_BUILD")  # set by ctest
    if build:
        env["MERAY_BUILD_DIR"] = build
    env["MERAY_DATA"] = DATA
    cmd = ["env", "-u", "DISPLAY", LAUNCHER, *args]
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def assert_clean_failure(result, status=None, *needles):
    """Non-zero exit, a one-line message on stderr naming `needles`, no traceback."""
    assert result.returncode != 0, result.stdout + result.stderr
    if status is not None:
        assert result.returncode == status, result.stderr
    assert "Traceback" not in result.stderr and "Traceback" not in result.stdout
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert "error" in lines[0]
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


# A 540-byte .vtu whose <Piece> declares 999,999,999,999 points and cells (issue 25 item 3).
HUGE_PIECE_VTU = """<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
<UnstructuredGrid><Piece NumberOfPoints="999999999999" NumberOfCells="999999999999">
<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0</DataArray></Points>
<Cells><DataArray type="Int64" Name="connectivity" format="ascii">0</DataArray>
<DataArray type="Int64" Name="offsets" format="ascii">1</DataArray>
<DataArray type="UInt8" Name="types" format="ascii">1</DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>
"""
