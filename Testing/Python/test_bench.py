"""`meray bench` end to end on a tiny scene (a smoke test: no timing is asserted).

Runs bin/meray bench --quick (320 tets, 32^2, one repeat, every renderer: meray ME/EME x each
integrator, VTK Bunyk x its integrators, ZSweep) with the test's X display, then checks the
JSON, the Markdown report and the plot, and rewrites the report with --from-json.
"""

import json
import os
import subprocess

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
LAUNCHER = os.path.join(ROOT, "bin", "meray")


def run(*args, timeout=600):
    env = dict(os.environ)
    if os.environ.get("MERAY_BUILD"):  # set by ctest
        env["MERAY_BUILD_DIR"] = os.environ["MERAY_BUILD"]
    return subprocess.run([LAUNCHER, "bench", *args], env=env, capture_output=True, text=True,
                          timeout=timeout)


def test01_quick_benchmark_end_to_end(tmp_path, figures):
    import meray.bench as bench

    result = run("--quick", "--output-dir", str(tmp_path))
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert "[  1/" in result.stdout and "ETA" in result.stdout  # progress while running
    with open(tmp_path / "benchmarks.json") as f:
        doc = json.load(f)
    assert doc["config"]["threads"] == 2 and doc["machine"]["cores"] >= 1
    rows = {(r["function"], r["renderer"]): r for r in doc["summary"]}
    for function in ("dense", "sparse"):
        for renderer in bench.ALL_RENDERERS:
            row = rows[(function, renderer)]
            assert not row["failures"], row["failures"]
            assert row["first"]["median"] > 0 and row["later"]["median"] > 0
            assert row["peak_delta_bytes"]["median"] >= 0
            m = row["metrics"]
            assert 0 <= m["covered_pixels"] <= 32 * 32
            if renderer.startswith("meray"):  # VTK's images may be empty (sparse TF: README)
                assert m["covered_pixels"] > 0
                assert row["lost_rays"] == 0
                assert row["missing_rays"] == 0
                assert row["aux_bytes_per_tet"] > 0
        # Errors in 1/255: the Reference against itself and ME against EME is exact; Linear
        # within 1e-3 (float32 output, ~1e-7 integral); partial pre-integration (128^2 table)
        # within 0.05.
        for mode in ("ME", "EME"):
            assert rows[(function, f"meray-{mode}-reference")]["metrics"]["max_error"] <= 1e-6
            assert rows[(function, f"meray-{mode}-linear")]["metrics"]["max_error"] <= 1e-3
            assert rows[(function, f"meray-{mode}-preint")]["metrics"]["max_error"] <= 0.05
            assert rows[(function, f"meray-{mode}-linear")]["metrics"]["defective_pixels"] == 0
    choice = doc["integrator_choice"]
    assert choice["fastest_qualifying"] is not None
    assert not choice["fastest_qualifying"].endswith("reference")
    text = (tmp_path / "benchmarks.md").read_text()
    for needle in ("## Machine", "Threads", "Choice of the default integrator",
                   "| meray-EME-linear |", "| vtk-zsweep |", "RMSE"):
        assert needle in text, needle
    try:
        import matplotlib  # noqa: F401

        assert (tmp_path / "benchmarks.png").stat().st_size > 1000
    except ImportError:
        pass
    figures("meray bench --quick", f"{len(doc['runs'])} measurements in {doc['total_seconds']:.0f} s")

    # The report is regenerated from the JSON without measuring.
    os.remove(tmp_path / "benchmarks.md")
    again = run("--from-json", str(tmp_path / "benchmarks.json"), "--note", "rewritten")
    assert again.returncode == 0, again.stderr
    assert "rewritten" in (tmp_path / "benchmarks.md").read_text()


def test02_bad_options_fail_cleanly():
    for args in (["--sizes", "0"], ["--repeats", "0"], ["--scenes", "nowhere"]):
        result = run("--quick", *args, timeout=120)
        assert result.returncode == 2, (args, result.stderr)
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and "error" in lines[0], result.stderr
        assert "Traceback" not in result.stderr
