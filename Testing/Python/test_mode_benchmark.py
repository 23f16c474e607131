"""scripts/mode_benchmark.py end to end on a tiny mesh (no timing is asserted): both modes render
every round, ME's images equal EME's, and bad arguments get a one-line error."""

import os
import re
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SCRIPT = os.path.join(ROOT, "scripts", "mode_benchmark.py")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          timeout=300)


def test01_tiny_interleaved_run():
    result = run("--n", "4", "--rounds", "3", "--size", "48", "--threads", "2")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    out = result.stdout
    assert "rt n = 4 (320 cells), 48², 2 thread(s), 3 rounds" in out
    assert len(re.findall(r"^  round \d/3: EME [0-9.]+ s, ME [0-9.]+ s$", out, re.M)) == 3
    for mode in ("EME", "ME"):
        assert re.search(rf"^{mode}: wall median [0-9.]+ s \(fastest [0-9.]+\), CPU median", out, re.M)
    ratios = re.search(r"^ME / EME: wall ([0-9.]+), CPU ([0-9.]+); each round \(wall\) \[(.*)\]$",
                       out, re.M)
    assert ratios and float(ratios.group(1)) > 0 and len(ratios.group(3).split(",")) == 3
    rounds = [float(r) for r in ratios.group(3).split(",")]
    paired = re.search(r"^ME / EME by round \(wall\): median ([0-9.]+), ME faster in (\d) of 3 "
                       r"rounds$", out, re.M)
    assert paired, out
    # Both printed to 3 decimals: the median is the middle round's ratio within rounding, and a
    # round counts as won exactly when its ratio is below 1 (0.9996 prints as 1.0).
    assert abs(float(paired.group(1)) - sorted(rounds)[1]) <= 0.0015
    won = int(paired.group(2))
    assert sum(1 for r in rounds if r < 1.0) <= won <= sum(1 for r in rounds if r <= 1.0)
    assert "images: ME's equal EME's in all 4 rounds" in out


def test02_bad_arguments():
    for args in (["--rounds", "0"], ["--n", "-2"], ["--size", "0"]):
        result = run(*args)
        assert result.returncode != 0
        assert result.stderr.strip().splitlines() == [
            "mode_benchmark.py: --n, --rounds, --threads and --size must be positive"], result.stderr
        assert "Traceback" not in result.stderr
    result = run("--function", "opaque")
    assert result.returncode != 0
    assert result.stderr.strip().splitlines() == [
        "mode_benchmark.py: --function must be one of dense, sparse, sparse10"], result.stderr


def test03_sparse_function():
    result = run("--n", "4", "--rounds", "1", "--size", "32", "--function", "sparse10")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert "rt n = 4 (320 cells), 32², 2 thread(s), 1 rounds, sparse10 transfer function" in result.stdout
    assert "images: ME's equal EME's in all 2 rounds" in result.stdout
