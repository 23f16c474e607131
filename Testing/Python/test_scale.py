"""scripts/scale_benchmark.py end to end on tiny meshes (a smoke test: no timing is asserted).

Runs the script with --quick (n = 4 and 6, 64², meray EME and ME, VTK Bunyk and ZSweep, each
in its watched worker) with the test's X display, checks the JSON and the Markdown report, and
rewrites the report with --from-json.
"""

import json
import os
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SCRIPT = os.path.join(ROOT, "scripts", "scale_benchmark.py")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          timeout=600)


def test01_quick_scale_run(tmp_path):
    result = run("--quick", "--output-dir", str(tmp_path))
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert "n=6 mesh: 343 points, 1,080 tets" in result.stdout  # progress lines
    with open(tmp_path / "scale.json") as f:
        doc = json.load(f)
    assert [m["cells"] for m in doc["meshes"]] == [320, 1080]
    assert all(m["ids_64bit"] and m["array_bytes"] > 0 for m in doc["meshes"])
    runs = {(r["spec"]["n"], r["spec"]["renderer"]): r for r in doc["runs"]}
    assert len(runs) == 8
    for (n, renderer), r in runs.items():
        assert "error" not in r, r["error"]
        assert r["first"]["seconds"] > 0 and r["peak_delta_bytes"] >= 0
        assert 0 < r["metrics"]["covered_pixels"] <= 64 * 64
        if renderer.startswith("meray"):
            assert r["first"]["lost_rays"] == 0 and r["later"]["lost_rays"] == 0
            assert r["first"]["missing_rays"] == 0 and r["later"]["missing_rays"] == 0
            assert r["meray_bytes"]["auxiliary"] > 0
    me = runs[(6, "meray-ME-preint")]["metrics"]  # ME draws EME's image
    assert me["defective_pixels"] == 0 and me["max_error"] <= 1e-6
    assert (tmp_path / "scale.png").stat().st_size > 0
    assert not (tmp_path / "scale.partial.json").exists()
    text = (tmp_path / "scale.md").read_text()
    for needle in ("## Machine", "## Meshes", "## VTK ZSweep", "## Scaling", "scale.png"):
        assert needle in text, needle
    (tmp_path / "scale.md").unlink()
    again = run("--from-json", str(tmp_path / "scale.json"), "--note", "rewritten")
    assert again.returncode == 0, again.stderr
    assert "- rewritten" in (tmp_path / "scale.md").read_text()


def test02_watch_kills_past_the_memory_limit_and_the_timeout():
    """A worker beyond its memory limit or its timeout is killed and reported as such."""
    from meray import benchtools

    hog = [sys.executable, "-c", "import time; b = bytearray(400 << 20); time.sleep(60)"]
    run = benchtools.run_worker(hog, env=dict(os.environ), timeout=50, memory_limit=200 << 20)
    assert run.killed and run.killed.startswith("killed at") and run.returncode is not None
    assert run.peak_rss > 200 << 20 and run.seconds < 50 and not run.timed_out
    sleeper = [sys.executable, "-c", "import time; time.sleep(60)"]
    run = benchtools.run_worker(sleeper, env=dict(os.environ), timeout=2, memory_limit=1 << 30)
    assert run.killed and run.killed.startswith("did not finish in") and run.seconds < 30
    assert run.timed_out
