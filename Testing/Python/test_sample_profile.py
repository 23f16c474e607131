"""scripts/sample_profile.py end to end on a small scene (no timing is asserted): the sampler
fires, every sample is attributed once, the report names the walk that ran and the kernel's
hottest instructions, and bad arguments get a one-line error."""

import json
import os
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SCRIPT = os.path.join(ROOT, "scripts", "sample_profile.py")
BUILD = os.environ.get("MERAY_BUILD", os.path.join(ROOT, "build"))


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, "--build-dir", BUILD, *args],
                          capture_output=True, text=True, timeout=300)


def test01_small_sampled_run(tmp_path):
    out = str(tmp_path / "profile")
    result = run("--n", "16", "--size", "320", "--frames", "8", "--output", out)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    with open(out + ".json") as f:
        report = json.load(f)
    functions = report["functions"]
    # Every sample is counted once, in a function of the library or in the mapping it fell in
    # (about 150 here at the kernel's 4 ms tick).
    assert report["samples"] >= 20 and sum(functions.values()) == report["samples"], report
    frames = report["frames"]
    assert len(frames) == 8 and all(f["lost_rays"] == 0 and f["missing_rays"] == 0 for f in frames)
    walk = frames[0]["walk"]
    assert walk in ("avx512", "avx2", "scalar"), walk
    # Most of a frame is the walk: the library holds the largest share of the samples.
    in_library = sum(c for name, c in functions.items() if not name.startswith("["))
    assert in_library > 0.5 * report["samples"], functions
    (hottest, rows), = report["hot"].items()
    assert rows and all(r["samples"] >= 0 for r in rows), rows
    assert rows == sorted(rows, key=lambda r: -r["samples"])
    with open(out + ".md") as f:
        text = f.read()
    assert f"walk `{walk}`" in text and "## Hottest instructions of" in text


def test02_bad_arguments_are_one_line_errors(tmp_path):
    result = run("--frames", "0", "--output", str(tmp_path / "p"))
    assert result.returncode != 0 and "Traceback" not in result.stderr
    assert result.stderr.strip().splitlines() == [
        "sample_profile.py: --n, --size, --threads, --frames and --period must be positive"]
    result = run("--build-dir", str(tmp_path), "--output", str(tmp_path / "p"))
    assert result.returncode != 0 and "Traceback" not in result.stderr
    assert "no build in" in result.stderr and len(result.stderr.strip().splitlines()) == 1
