#!/usr/bin/env python3
"""Render() on the stress families of test_render_oracle, judged by the exact oracle, for
meray ME and EME, VTK's Bunyk ray caster and VTK's ZSweep: docs/robustness_table.{md,json}
(robustness.md quotes the table).

The scenes are test_render_oracle's own (``SCENES`` in Testing/Support/render_oracle_scenes.py,
which the test and this script share: the literal cases of issue 14 and the seeded random
scenes), at their sizes there (16^2 to 128^2), each with a homogeneous medium (constant
attenuation sigma, white), so that a pixel's exact opacity is 1 - exp(-sigma L) for the exact
inside length L of its ray from the CGAL oracle (Testing/Support/oracle_scenes.py).

* meray (ME, EME): RenderToImage with path lengths (``meray.render_array``), RayOffset as in the
  test; per pixel ``oracle_scenes.judge``: *defective* = missing + wrong + spurious path
  lengths (1e-9 of the diagonal + float32 rounding; rays in boundary face planes accept any of
  the oracle's answers). *lost* and *missing* are the mapper's own counts
  (GetLastLostRayCount, GetLastMissingRayCount); the oracle's missing pixels (covered, path
  length 0) are recorded beside them in the JSON.
* VTK (Bunyk with the linear integrator, ZSweep with the linear integrator): an off-screen
  window of the scene's size, RayOffset 0 for the oracle (VTK's rays pass through pixel
  corners), the camera's clipping range reset to the mesh, each render in its own worker
  process (killed after --timeout seconds: ZSweep with the eye inside the mesh does not
  finish). The exact window image is the oracle's opacity through the display step
  (vtk_windows.display_resample; for rays in boundary face planes, the range between the
  oracle's smallest and largest answers). *defective* = pixels off the exact image by more
  than 3/255; *missing* = those of them that are black (the exact image above 3/255)
  (render_oracle_scenes.VTK_TOLERANCE, test_render_oracle's too: VTK truncates to bytes, works in float32 and maps
  pixels a little differently). VTK counts no lost rays.

Usage (VTK's Python; without a DISPLAY it re-runs itself under ``xvfb-run -a``):

  /usr/bin/python3 scripts/robustness_table.py                    # docs/robustness_table.*
  ... --scenes 'copies-.*' --output-dir /tmp/r                     # a subset
  ... --markdown-only                                              # rewrite the .md
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# What this script shares with the tests (scenes, oracle, windows); never the tests themselves.
SUPPORT = os.path.join(ROOT, "Testing", "Support")
COMMAND = "/usr/bin/python3 scripts/robustness_table.py"
RENDERERS = ["meray-ME", "meray-EME", "vtk-bunyk", "vtk-zsweep"]
LABELS = {"meray-ME": "meray ME", "meray-EME": "meray EME", "vtk-bunyk": "VTK Bunyk",
          "vtk-zsweep": "VTK ZSweep"}
# Families, in the order of the table: (label, regular expression on the scene name).
FAMILIES = [
    ("extreme zoom, parallel (1 to 1e12)", r"parallel-zoom-"),
    ("extreme zoom, perspective (1 to 1e12)", r"perspective-zoom-"),
    ("eye 1e-3 to 1e-12 in front of a boundary face", r"eye-.*-before-face"),
    ("eye 1e-3 to 1e-12 in front of a boundary vertex", r"eye-.*-before-vertex"),
    ("eye 1e-3 to 1e-12 in front of a boundary edge", r"eye-.*-before-edge"),
    ("eye inside: a cell, 1e-9 behind a face, 1e-12 off a vertex and an edge", r"eye-inside-"),
    ("cameras along boundary faces (parallel, perspective)", r"along-"),
    ("8, 9 and 20 overlapping copies of a cube", r"copies-"),
    ("fuzzer: seeded random meshes and views", r"random-"),
]


def setup_paths():
    build = os.environ.setdefault("MERAY_BUILD", os.path.join(ROOT, "build"))
    os.environ.setdefault("MERAY_DATA", os.path.join(ROOT, "Data"))
    sys.path.insert(0, os.path.join(build, "lib", "python3", "dist-packages"))
    sys.path.insert(0, SUPPORT)


def family_of(name):
    for label, pattern in FAMILIES:
        if re.match(pattern, name):
            return label
    raise ValueError(f"scene {name} belongs to no family")


def scene_geometry(scenes, name):
    """(grid, camera, width, height, RayOffset, what) of a test_render_oracle scene."""
    mesh, cam, w, h, offset = scenes.SCENES[name]
    if cam is None:
        grid, camera, what = mesh()
    else:
        grid, camera, what = mesh(), cam(), name
    return grid, camera, w, h, offset, what


# --------------------------------------------------------------------------------------------
# The VTK worker: one mapper, one window, one image
# --------------------------------------------------------------------------------------------

def worker(name, renderer, sigma, out):
    import numpy as np
    import render_oracle_scenes as scenes
    import vtk_windows
    from vtkmodules.vtkRenderingVolume import (
        vtkUnstructuredGridHomogeneousRayIntegrator,
        vtkUnstructuredGridLinearRayIntegrator,
        vtkUnstructuredGridVolumeRayCastMapper,
        vtkUnstructuredGridVolumeZSweepMapper,
    )

    grid, camera, w, h, _, _ = scene_geometry(scenes, name)
    if renderer == "vtk-bunyk":
        mapper = vtkUnstructuredGridVolumeRayCastMapper()
        mapper.AutoAdjustSampleDistancesOff()
        mapper.SetImageSampleDistance(1.0)
        mapper.SetRayIntegrator(vtkUnstructuredGridLinearRayIntegrator())
    else:
        mapper = vtkUnstructuredGridVolumeZSweepMapper()
        mapper.AutoAdjustSampleDistancesOff()
        mapper.SetImageSampleDistance(1.0)
        mapper.SetRayIntegrator(vtkUnstructuredGridHomogeneousRayIntegrator())
    mapper.SetInputData(grid)
    win = vtk_windows.Window(w, h)
    win.add_volume(mapper, scenes.homogeneous_property(grid, sigma))
    win.renderer.SetActiveCamera(camera)
    win.renderer.ResetCameraClippingRange(grid.GetBounds())
    win.window.Render()
    np.save(out, win.grab())
    win.close()


# --------------------------------------------------------------------------------------------
# Judging
# --------------------------------------------------------------------------------------------

def judge_meray(scenes, oracle_scenes, grid, camera, w, h, offset, sigma, exact, mode):
    import meray

    diag = oracle_scenes.diagonal(grid.GetBounds())
    m = scenes.make_mapper(grid, mode, offset)
    volume = meray.make_volume(m, scenes.homogeneous_property(grid, sigma))
    _, length = meray.render_array(m, volume, camera, w, h, path_length=True)
    j = oracle_scenes.judge(exact, length, scenes.TOLERANCE * diag)
    return {"covered": j.covered, "lost": int(m.GetLastLostRayCount()),
            "missing": int(m.GetLastMissingRayCount()), "oracle_missing": j.missing,
            "wrong": j.wrong, "spurious": j.spurious,
            "defective": j.missing + j.wrong + j.spurious}


def judge_vtk(vtk_windows, oracle_scenes, scenes, image, exact, sigma):
    import numpy as np

    models = [vtk_windows.display_resample(np.repeat(
        oracle_scenes.homogeneous_alpha(np.nan_to_num(exact[..., k]), sigma)[..., None], 4,
        axis=-1)) for k in (1, 2)]
    lo, hi = np.minimum(models[0], models[1]), np.maximum(models[0], models[1])
    rgb_lo, rgb_hi, rgb = lo[..., :3], hi[..., :3], image[..., :3]
    deviation = np.maximum((rgb_lo - rgb).max(axis=-1), (rgb - rgb_hi).max(axis=-1))
    covered = rgb_lo.max(axis=-1) > scenes.VTK_TOLERANCE
    missing = covered & (rgb.max(axis=-1) == 0.0)
    return {"covered": int(covered.sum()), "missing": int(missing.sum()),
            "defective": int((deviation > scenes.VTK_TOLERANCE).sum())}


def run(args):
    import numpy as np
    import oracle_scenes
    import render_oracle_scenes as scenes
    import vtk_windows
    from meray import benchtools

    names = [n for n in scenes.SCENES if re.fullmatch(args.scenes, n)]
    doc = {"command": COMMAND, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
           "commit": benchtools.git_commit(ROOT),
           "timeout_seconds": args.timeout, "scenes": []}
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="meray-robustness-") as work:
        for k, name in enumerate(names):
            grid, camera, w, h, offset, sigma, exact, unbalanced, what = scenes.scene(name)
            entry = {"name": name, "what": what, "family": family_of(name), "width": w,
                     "height": h, "pixels": w * h, "unbalanced": unbalanced, "results": {}}
            for mode in ("ME", "EME"):
                entry["results"][f"meray-{mode}"] = judge_meray(
                    scenes, oracle_scenes, grid, camera, w, h, offset, sigma, exact, mode)
            exact0 = exact
            if offset != 0.0:
                exact0, _ = oracle_scenes.exact_lengths(grid, camera, w, h, 0.0, work)
            for renderer in ("vtk-bunyk", "vtk-zsweep"):
                out = os.path.join(work, f"{name}-{renderer}.npy")
                cmd = [sys.executable, os.path.abspath(__file__), "--worker", name, renderer,
                       repr(sigma), out]
                t = time.perf_counter()
                try:
                    proc = subprocess.run(cmd, capture_output=True, text=True,
                                          timeout=args.timeout)
                    failed = proc.returncode != 0 or not os.path.exists(out)
                    reason = (proc.stderr.strip().splitlines() or ["no image"])[-1]
                except subprocess.TimeoutExpired:
                    failed, reason = True, f"did not finish in {args.timeout:g} s"
                if failed:
                    entry["results"][renderer] = {"error": reason}
                else:
                    entry["results"][renderer] = judge_vtk(vtk_windows, oracle_scenes, scenes,
                                                           np.load(out), exact0, sigma)
                entry["results"][renderer]["seconds"] = round(time.perf_counter() - t, 2)
            doc["scenes"].append(entry)
            cells = ", ".join(
                f"{r}: " + (f"ERROR {v['error']}" if "error" in v else
                            f"{v.get('lost', '-')}/{v['missing']}/{v['defective']}")
                for r, v in entry["results"].items())
            print(f"[{time.perf_counter() - start:6.0f} s] {k + 1}/{len(names)} {name} {w}x{h}: "
                  f"lost/missing/defective {cells}", flush=True)
    doc["total_seconds"] = round(time.perf_counter() - start, 1)
    return doc


# --------------------------------------------------------------------------------------------
# The report
# --------------------------------------------------------------------------------------------

def summarise(doc):
    rows = []
    for label, _ in FAMILIES:
        scenes = [s for s in doc["scenes"] if s["family"] == label]
        if not scenes:
            continue
        row = {"family": label, "scenes": len(scenes),
               "pixels": sum(s["pixels"] for s in scenes),
               "covered": sum(s["results"]["meray-EME"]["covered"] for s in scenes)}
        for r in RENDERERS:
            done = [s["results"][r] for s in scenes if "error" not in s["results"][r]]
            row[r] = {key: sum(v[key] for v in done) for key in ("missing", "defective")}
            if r.startswith("meray"):
                row[r]["lost"] = sum(v["lost"] for v in done)
                row[r]["oracle_missing"] = sum(v["oracle_missing"] for v in done)
            row[r]["failed"] = len(scenes) - len(done)
        rows.append(row)
    return rows


def write_markdown(path, doc):
    rows = summarise(doc)
    lines = [
        "# Render() judged by the exact oracle, per stress family",
        "",
        "Regenerate with (about " + f"{doc['total_seconds'] / 60:.0f}" + " minutes here; without a "
        "DISPLAY it re-runs itself under `xvfb-run -a`):",
        "",
        "```",
        doc["command"],
        "```",
        "",
        f"Measured at commit **{doc['commit']}** ({doc['date']}). The scenes are "
        "`test_render_oracle`'s (`SCENES` in `Testing/Support/render_oracle_scenes.py`), at its "
        "sizes (16² to 128²), with a homogeneous medium; the script's docstring defines every "
        "count. Cells: **lost / missing / defective** pixels summed over the family's scenes.",
        "",
        "- meray: `RenderToImage` with path lengths; *lost* and *missing* are the mapper's own "
        "counts (`GetLastLostRayCount`, `GetLastMissingRayCount`); *defective*: path length "
        "missing, wrong or spurious against the oracle (1e-9 of the diagonal + float32).",
        "- VTK (no lost-ray count: —): in a window, against the oracle's exact window image; "
        "*defective*: off by more than 3/255; *missing*: those of them that are black. "
        f"Each render in a worker killed after {doc['timeout_seconds']:g} s (a cell then says "
        "how many scenes did not finish; their pixels are not counted).",
        "",
        "| family | scenes | pixels | covered | " + " | ".join(LABELS[r] for r in RENDERERS)
        + " |",
        "|---|---:|---:|---:|" + "---:|" * len(RENDERERS),
    ]
    total = {"scenes": 0, "pixels": 0, "covered": 0}
    for r in RENDERERS:
        total[r] = {"lost": 0, "missing": 0, "defective": 0, "failed": 0}
    for row in rows:
        cells = []
        for r in RENDERERS:
            v = row[r]
            lost = f"{v['lost']:,}" if "lost" in v else "—"
            cell = f"{lost} / {v['missing']:,} / {v['defective']:,}"
            if v["failed"]:
                cell += f" ({v['failed']} not finished)"
            cells.append(cell)
            for key in ("missing", "defective", "failed"):
                total[r][key] += v[key]
            total[r]["lost"] += v.get("lost", 0)
        for key in ("scenes", "pixels", "covered"):
            total[key] += row[key]
        lines.append(f"| {row['family']} | {row['scenes']} | {row['pixels']:,} | "
                     f"{row['covered']:,} | " + " | ".join(cells) + " |")
    cells = []
    for r in RENDERERS:
        v = total[r]
        lost = f"{v['lost']:,}" if r.startswith("meray") else "—"
        cells.append(f"**{lost} / {v['missing']:,} / {v['defective']:,}**"
                     + (f" ({v['failed']} not finished)" if v["failed"] else ""))
    lines.append(f"| **all** | {total['scenes']} | {total['pixels']:,} | {total['covered']:,} | "
                 + " | ".join(cells) + " |")
    oracle_missing = {r: sum(row[r]["oracle_missing"] for row in rows) for r in RENDERERS[:2]}
    lines += [
        "",
        "The oracle's own count of meray's missing pixels (covered, path length 0): "
        + ", ".join(f"{LABELS[r]} {v:,}" for r, v in oracle_missing.items())
        + ". Per scene: `robustness_table.json`.",
        "",
    ]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output-dir", default=os.path.join(ROOT, "docs"))
    parser.add_argument("--scenes", default=".*", help="regular expression on the scene names")
    parser.add_argument("--timeout", type=float, default=30.0,
                        help="seconds before a VTK worker is killed")
    parser.add_argument("--markdown-only", action="store_true",
                        help="rewrite robustness_table.md from its .json")
    parser.add_argument("--worker", nargs=4, metavar=("SCENE", "RENDERER", "SIGMA", "OUT"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    json_path = os.path.join(args.output_dir, "robustness_table.json")
    md_path = os.path.join(args.output_dir, "robustness_table.md")
    if args.markdown_only:
        with open(json_path) as f:
            write_markdown(md_path, json.load(f))
        return 0
    setup_paths()
    if args.worker:
        name, renderer, sigma, out = args.worker
        worker(name, renderer, float(sigma), out)
        return 0
    from meray import benchtools

    try:
        status = benchtools.rerun_under_xvfb([sys.executable, os.path.abspath(__file__)]
                                             + sys.argv[1:])
    except OSError as e:
        sys.exit(f"robustness_table: error: {e}")
    if status is not None:
        return status
    doc = run(args)
    os.makedirs(args.output_dir, exist_ok=True)
    with open(json_path, "w") as f:
        json.dump(doc, f, indent=1)
    write_markdown(md_path, doc)
    print(f"robustness_table: wrote {md_path} and .json in {doc['total_seconds']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
