#!/usr/bin/python3
"""Scale: meray and VTK's unstructured-grid mappers on a 20 M-tetrahedron mesh at 1024².

The mesh is meray bench's rt scene at a larger n: vtkRTAnalyticSource on an n³-cell grid split
into 5 tetrahedra per cube by vtkDataSetTriangleFilter (meray.data.rt_analytic; n = 160 gives
20,480,000 tetrahedra, 64-bit cell ids). For every mesh size (default n = 60, the bench's 1.08 M
tets, then n = 160) it renders, one renderer at a time, each in its own worker process (meray
bench's worker: `python -m meray.bench --worker`, so camera, transfer function and settings are
those of the bench's rt dense scene): meray EME and ME (default integrator, --threads threads,
RenderToImage), VTK's vtkUnstructuredGridVolumeRayCastMapper (Bunyk) and
vtkUnstructuredGridVolumeZSweepMapper (offscreen windows: the script re-runs itself under
`xvfb-run -a` without a DISPLAY). Each worker times a first frame (fresh mapper: preprocessing
included) and a later frame (camera Azimuth(2)) and reports its peak RSS minus its RSS with the
mesh loaded. This script watches each worker: it is killed when its RSS exceeds --memory-limit
GiB (lowered to what the machine has available when the worker starts) or when it runs longer
than its timeout, and the report says so.

Writes <output-dir>/scale.md, scale.json (raw numbers) and scale.png (meray EME's later frame of
the largest mesh); <output-dir>/scale.partial.json holds the measurements so far, and
--from-json rewrites the report from it or from scale.json without measuring.

    PYTHONPATH=build/lib/python3/dist-packages:build/lib /usr/bin/python3 \\
        scripts/scale_benchmark.py [--n 60 160] [--size 1024] [--threads 2]
    ... scripts/scale_benchmark.py --quick          # smoke test: n = 4 and 6, 64², seconds
    ... scripts/scale_benchmark.py --from-json docs/scale.json
"""

import argparse
import datetime
import json
import os
import shlex
import shutil
import sys
import tempfile
import time

from meray import bench, benchtools
from meray.benchtools import GIB
from meray.vtkcompat import cell_types_array
RENDERERS = ["meray-EME-preint", "meray-ME-preint", "vtk-bunyk", "vtk-zsweep"]
LABELS = {
    "meray-EME-preint": "meray EME (preint)",
    "meray-ME-preint": "meray ME (preint)",
    "vtk-bunyk": "VTK Bunyk ray cast",
    "vtk-zsweep": "VTK ZSweep",
}
# The image every other renderer's image is compared with, at the same mesh size.
BASE = "meray-EME-preint"
START = time.perf_counter()
# On a terminal, a bar on stderr over the meshes and measurements (the log stays on stdout).
BAR = None


def log(message):
    elapsed = time.perf_counter() - START
    stamp = datetime.datetime.now().strftime("%H:%M:%S")
    line = f"[{stamp} +{benchtools.fmt_duration(elapsed)}] {message}"
    if BAR is not None:
        BAR.print(line)
    else:
        print(line, flush=True)


# --------------------------------------------------------------------------------------------
# The mesh worker: builds the mesh once in its own process and reports its size.
# --------------------------------------------------------------------------------------------

def array_bytes(array):
    return 0 if array is None else array.GetNumberOfValues() * array.GetDataTypeSize()


def mesh_worker(n):
    import meray

    rss_before = benchtools.memory_status()["VmRSS"]
    t = time.perf_counter()
    grid = meray.data.rt_analytic(n)
    seconds = time.perf_counter() - t
    cells = grid.GetCells()
    arrays = {
        "points": array_bytes(grid.GetPoints().GetData()),
        "connectivity": array_bytes(cells.GetConnectivityArray()),
        "offsets": array_bytes(cells.GetOffsetsArray()),
        "cell_types": array_bytes(cell_types_array(grid)),
        "point_scalars": array_bytes(grid.GetPointData().GetScalars()),
    }
    return {
        "n": n, "points": grid.GetNumberOfPoints(), "cells": grid.GetNumberOfCells(),
        "build_seconds": seconds, "arrays": arrays, "array_bytes": sum(arrays.values()),
        "actual_memory_bytes": grid.GetActualMemorySize() * 1024,
        "ids_64bit": bool(cells.IsStorage64Bit()),
        "point_type": grid.GetPoints().GetData().GetDataTypeAsString(),
        "rss_delta_bytes": benchtools.memory_status()["VmRSS"] - rss_before,
    }


# --------------------------------------------------------------------------------------------
# Running one worker under watch.
# --------------------------------------------------------------------------------------------

def run_watched(args, spec_or_n, env, timeout, tag):
    """One measurement: a meray bench worker (spec dict) or the mesh worker (n)."""
    mem = benchtools.meminfo()
    limit = min(args.memory_limit * GIB, mem["MemAvailable"] - 1.0 * GIB)
    load = os.getloadavg()
    log(f"{tag}: start; machine available {mem['MemAvailable'] / GIB:.1f} of "
        f"{mem['MemTotal'] / GIB:.1f} GiB, memory limit {limit / GIB:.1f} GiB, timeout "
        f"{timeout / 60:g} min, load {load[0]:.2f}")
    if isinstance(spec_or_n, dict):
        cmd = [sys.executable, "-m", "meray.bench", "--worker", json.dumps(spec_or_n)]
    else:
        cmd = [sys.executable, os.path.abspath(__file__), "--mesh-worker", str(spec_or_n)]

    def report(seconds, rss, peak, available):
        log(f"  {tag}: running {benchtools.fmt_duration(seconds)}, RSS {rss / GIB:.2f} GiB "
            f"(peak {peak / GIB:.2f}), machine available {available / GIB:.1f} GiB, "
            f"load {os.getloadavg()[0]:.2f}")

    run = benchtools.run_worker(cmd, env=env, timeout=timeout, memory_limit=limit, report=report)
    result = benchtools.last_result(run.stdout) if not run.killed else None
    record = {"available_bytes_at_start": mem["MemAvailable"], "memory_limit_bytes": limit,
              "timeout_seconds": timeout, "loadavg_at_start": load[0],
              "loadavg_at_end": os.getloadavg()[0], "watched_peak_rss_bytes": run.peak_rss,
              "wall_seconds": run.seconds}
    tail = benchtools.tail(run.stderr)
    if result is None:
        record["error"] = run.killed or f"worker exit status {run.returncode}"
        if tail:
            record["stderr"] = tail
        log(f"{tag}: FAILED after {benchtools.fmt_duration(run.seconds)}: {record['error']}"
            + (f"\n    {tail}" if tail and not run.killed else ""))
        return record
    if tail:
        record["stderr"] = tail
    result.update(record)
    return result


# --------------------------------------------------------------------------------------------
# The driver.
# --------------------------------------------------------------------------------------------

def image_stats(result, base_image, diag):
    """Covered pixels (and, against the base renderer's image, defective pixels and errors) of a
    worker's saved image; returns the image (rgb, path) and the metrics."""
    import numpy as np

    with np.load(result["spec"]["image_out"]) as data:
        rgb, path = data["rgb"], data["path"]
    path = path if path.size else None
    if base_image is None:  # the base itself: its coverage only
        metrics = {"covered_pixels": int((path > 0).sum()) if path is not None
                   else int((rgb.max(axis=1) * 255.0 > 0.25).sum())}
    else:
        metrics = bench.image_metrics(rgb, path, base_image[0], base_image[1], diag,
                                      quantised=path is None)
    return (rgb, path), metrics


def measure(args, doc, env, save):
    global BAR
    from meray.progress import Progress

    image_dir = tempfile.mkdtemp(prefix="meray-scale-")
    BAR = Progress("scale_benchmark", total=len(args.n) * (1 + len(args.renderers)), unit="runs")
    try:
        for n in args.n:
            tag = f"n={n} mesh"
            mesh = run_watched(args, n, env, args.mesh_timeout * 60, tag)
            doc["meshes"].append(mesh)
            save()
            BAR.advance()
            if "error" in mesh:
                BAR.advance(len(args.renderers))
                continue
            log(f"{tag}: {mesh['points']:,} points, {mesh['cells']:,} tets, "
                f"{mesh['array_bytes'] / 2**20:,.0f} MiB in VTK arrays, built in "
                f"{mesh['build_seconds']:.1f} s")
            base_image = None
            for renderer in args.renderers:
                tag = f"n={n} {args.size}² {renderer}"
                spec = {"scene": "rt", "function": args.function, "n": n, "size": args.size,
                        "renderer": renderer, "threads": args.threads,
                        "preint_size": args.preint_size,
                        "image_out": os.path.join(image_dir, f"{n}-{renderer}.npz")}
                timeout = 60 * getattr(args, renderer.split("-")[0] + "_timeout")
                if renderer == "vtk-zsweep":
                    timeout = 60 * args.zsweep_timeout
                result = run_watched(args, spec, env, timeout, tag)
                result.setdefault("spec", spec)
                if "error" not in result:
                    image, result["metrics"] = image_stats(result, base_image, result["diagonal"])
                    if renderer == BASE:
                        base_image = image
                        if n == max(args.n):
                            write_image(os.path.join(args.output_dir, "scale.png"), image[0],
                                        args.size)
                    os.remove(spec["image_out"])
                    log(f"{tag}: {row_summary(result)}")
                result["spec"].pop("image_out", None)
                doc["runs"].append(result)
                save()
                BAR.advance()
    finally:
        BAR.close()
        BAR = None
        shutil.rmtree(image_dir, ignore_errors=True)


def write_image(path, rgb, size):
    import meray

    meray.write_png(path, rgb.reshape(size, size, 3)[::-1])  # worker images: bottom row first


def row_summary(r):
    text = (f"first {r['first']['seconds']:.2f} s, later {r['later']['seconds']:.2f} s, "
            f"peak ΔRSS {r['peak_delta_bytes'] / 2**20:,.0f} MiB "
            f"({r['peak_delta_bytes'] / r['cells']:.1f} B/tet)")
    if "meray_bytes" in r:
        lost = max(r["first"]["lost_rays"], r["later"]["lost_rays"])
        text += (f", aux {r['meray_bytes']['auxiliary'] / r['cells']:.1f} B/tet, lost rays {lost}"
                 f", missing rays {benchtools.missing_rays(r)}")
    m = r.get("metrics", {})
    text += f", covered {m.get('covered_pixels', '?'):,} px"
    if "defective_pixels" in m:
        text += f", defective vs {BASE} {m['defective_pixels']:,} px, max {m['max_error']:.3g}/255"
    return text


# --------------------------------------------------------------------------------------------
# The report.
# --------------------------------------------------------------------------------------------

def mib(value):
    return f"{value / 2**20:,.0f}"


def fmt_n(value, digits=2):
    return "—" if value is None else f"{value:.{digits}f}"


def result_cells(r):
    """The table cells of one measurement (renderer and mesh size given by the row)."""
    if "error" in r:
        return [f"**{r['error']}**"] + ["—"] * 9 + [
            f"{r['watched_peak_rss_bytes'] / GIB:.1f} GiB peak RSS (watched)"]
    cells = r["cells"]
    m = r.get("metrics", {})
    meray_row = "meray_bytes" in r
    pre = (f"{r['first']['mapper_preprocess_seconds']:.2f}" if meray_row else "—")
    missing = benchtools.missing_rays(r) if meray_row else -1
    lost = (f"{max(r['first']['lost_rays'], r['later']['lost_rays']):,} / "
            + (f"{missing:,}" if missing >= 0 else "—") if meray_row else "—")
    aux = f"{r['meray_bytes']['auxiliary'] / cells:.1f}" if meray_row else "—"
    defective = (f"{m['defective_pixels']:,} / {m['max_error']:.3g}"
                 if "defective_pixels" in m else "(base)")
    return [
        f"{r['first']['seconds']:.2f}", f"{r['later']['seconds']:.2f}",
        f"{r['first']['cpu_seconds']:.1f} / {r['later']['cpu_seconds']:.1f}", pre,
        f"{mib(r['peak_delta_bytes'])} ({r['peak_delta_bytes'] / cells:.0f} B/tet)",
        f"{mib(r['rss_baseline'])}", aux, lost, f"{m.get('covered_pixels', 0):,}", defective,
        f"{r['watched_peak_rss_bytes'] / GIB:.2f} GiB",
    ]


def scaling_lines(doc):
    """Per renderer, largest mesh against the smallest: time and memory per tetrahedron."""
    sizes = sorted({m["cells"] for m in doc["meshes"] if "cells" in m})
    if len(sizes) < 2:
        return []
    small, big = sizes[0], sizes[-1]
    lines = ["", "## Scaling", "",
             f"Largest mesh ({big:,} tets) against the smallest ({small:,} tets, "
             f"{big / small:.1f}× the tetrahedra; a ray crosses "
             f"{(big / small) ** (1 / 3):.2f}× as many cells): later-frame time, nanoseconds "
             "of later frame per tetrahedron, peak ΔRSS per tetrahedron.", "",
             "| renderer | later frame s (small → large) | ratio | ns/tet later frame (small → "
             "large) | first frame s (small → large) | ratio | peak ΔRSS B/tet (small → large) |",
             "|---|---|---:|---|---|---:|---|"]
    for renderer in doc["config"]["renderers"]:
        rows = {r["cells"]: r for r in doc["runs"]
                if r["spec"]["renderer"] == renderer and "cells" in r and "error" not in r}
        if small not in rows or big not in rows:
            continue
        a, b = rows[small], rows[big]
        lines.append(
            f"| {LABELS.get(renderer, renderer)} | {a['later']['seconds']:.2f} → "
            f"{b['later']['seconds']:.2f} | {b['later']['seconds'] / a['later']['seconds']:.1f} | "
            f"{a['later']['seconds'] / small * 1e9:.0f} → "
            f"{b['later']['seconds'] / big * 1e9:.0f} | "
            f"{a['first']['seconds']:.2f} → {b['first']['seconds']:.2f} | "
            f"{b['first']['seconds'] / a['first']['seconds']:.1f} | "
            f"{a['peak_delta_bytes'] / small:.0f} → {b['peak_delta_bytes'] / big:.0f} |")
    return lines


def write_report(doc, out_dir):
    m, b, cfg = doc["machine"], doc["build"], doc["config"]
    tets = max([mesh["cells"] for mesh in doc["meshes"] if "cells" in mesh], default=0)
    lines = [f"# Scale: {tets / 1e6:.3g} M tetrahedra at {cfg['size']}²", ""]
    lines.append(f"Generated by `scripts/scale_benchmark.py` on {doc['date']} (total "
                 f"{benchtools.fmt_duration(doc['total_seconds'])}). Regenerate with:")
    lines += ["", "```", doc["command"], "```", ""]
    lines += ["## Machine", ""]
    lines.append(f"- CPU: {m.get('cpu_model', '?')} ({m.get('cpu_mhz', '?')} MHz, cache "
                 f"{m.get('cache', '?')}), {m.get('cores')} cores; memory "
                 f"{m.get('memory_gib', '?')} GiB; kernel {m.get('kernel')}; VTK "
                 f"{m.get('vtk_version', '?')}")
    lines.append(f"- meray: commit {b.get('commit', '?')}"
                 + (" with uncommitted changes" if b.get("tracked_changes") else "")
                 + f", {b.get('build_type', '?')} build")
    lines.append(f"- Load average (1 min) at start / end: {doc['loadavg_start']:.2f} / "
                 f"{doc['loadavg_end']:.2f} (a shared machine: other jobs ran too, so wall times "
                 "are inflated; the CPU seconds are less sensitive)")
    lines.append(f"- Threads: meray {cfg['threads']}, VTK's ray cast mapper {cfg['threads']}; "
                 "ZSweep is single-threaded")
    lines += ["", "## Setup", ""]
    function = cfg.get("function", "dense")
    described = {
        "dense": "opacity ramp 0 → 1 over the scalar range, unit distance 0.25 × the "
                 "bounding-box diagonal",
        "sparse": "three opacity tents over a blue-white-orange ramp, most cells transparent "
                  "(`meray bench --functions sparse`)",
        "sparse10": "one opacity tent around the value of the middle tenth of the cells, the "
                    "rest transparent (`meray bench --functions sparse10`)"}[function]
    lines.append(
        f"- Image {cfg['size']}², the camera and the {function} transfer function of `meray bench`'s rt "
        f"scene (perspective 30°, azimuth 30°, elevation 20°, fitted to the bounds; {described}), meray with "
        "`SetRayOffset(0)` and `SetMaximumOpacity(1)` as in the bench, VTK Bunyk with "
        "`AutoAdjustSampleDistances` off and its default integrator "
        "(vtkUnstructuredGridPreIntegration).")
    lines.append(
        "- Each measurement is one worker process of `meray bench` (`python -m meray.bench "
        "--worker`): it builds the mesh, opens its window (VTK) or allocates its output arrays "
        "(meray), records its RSS (**RSS with mesh**), resets the peak-RSS counter, times the "
        "**first frame** (fresh mapper, all preprocessing included) and a **later frame** after "
        "`Azimuth(2)`, and reports **peak ΔRSS** = peak RSS − RSS with mesh. **CPU s**: user + "
        "system seconds of the frame, all threads. **aux B/tet**: meray's `GetAuxiliaryBytes()` "
        "per tetrahedron. **lost / missing rays**: "
        "`GetLastLostRayCount()` / `GetLastMissingRayCount()`, the larger of the two frames. "
        "**covered px**: meray, rays with a "
        "non-zero path length; VTK, non-zero pixels of the 8-bit window.")
    lines.append(
        f"- **defective px / max error**: against `{BASE}`'s image of the same mesh (not the "
        "Reference integrator, whose own distance from it `docs/integrators.md` gives), as "
        "`meray bench` counts them: coverage differs where the brighter pixel is ≥ 2/255 (VTK), or "
        "path length off by more than 1e-4 × diagonal (meray); max error in 1/255 over the covered "
        "pixels (VTK's include 8-bit quantisation and its display helper's resampling by up to half "
        "a pixel, docs/robustness.md bug 9, and Bunyk stops rays at opacity "
        "0.99).")
    lines.append(
        f"- The script polls each worker's RSS every {benchtools.POLL_SECONDS:g} s "
        "(**watched peak**) and "
        f"kills it beyond {cfg['memory_limit_gib']:g} GiB (or less, when the machine had less "
        f"available at its start) or after its timeout (meray "
        f"{cfg['timeouts_min']['meray']:g} min, Bunyk {cfg['timeouts_min']['vtk']:g} min, "
        f"ZSweep {cfg['timeouts_min']['zsweep']:g} min, everything in the worker included); one "
        "worker at a time.")
    lines += ["", "## Meshes", "",
              "| n | points | tetrahedra | VTK arrays MiB | B/tet | points MiB | connectivity MiB "
              "| offsets MiB | types MiB | scalars MiB | build s | GetActualMemorySize MiB |",
              "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for mesh in doc["meshes"]:
        if "error" in mesh:
            lines.append(f"| {mesh.get('n', '?')} | {mesh['error']} |" + " |" * 11)
            continue
        a = mesh["arrays"]
        lines.append(
            f"| {mesh['n']} | {mesh['points']:,} | {mesh['cells']:,} | "
            f"{mib(mesh['array_bytes'])} | "
            f"{mesh['array_bytes'] / mesh['cells']:.1f} | {mib(a['points'])} | "
            f"{mib(a['connectivity'])} | {mib(a['offsets'])} | {mib(a['cell_types'])} | "
            f"{mib(a['point_scalars'])} | {mesh['build_seconds']:.1f} | "
            f"{mib(mesh['actual_memory_bytes'])} |")
    if doc["meshes"] and "point_type" in doc["meshes"][-1]:
        last = doc["meshes"][-1]
        lines += ["", f"Points are {last['point_type']}, cell ids "
                  f"{'64' if last['ids_64bit'] else '32'}-bit (vtkCellArray storage); built by "
                  "`meray.data.rt_analytic(n)` (vtkDataSetTriangleFilter), in the mesh worker "
                  "and again in every renderer's worker."]
    header = ("| tets | first frame s | later frame s | CPU s first / later | meray preprocess s "
              "| peak ΔRSS MiB | RSS with mesh MiB | aux B/tet | lost / missing rays | covered px "
              f"| defective px / max error vs {BASE} | watched peak RSS |")
    for renderer in cfg["renderers"]:
        rows = [r for r in doc["runs"] if r["spec"]["renderer"] == renderer]
        if not rows:
            continue
        lines += ["", f"## {LABELS.get(renderer, renderer)} (`{renderer}`)", "", header,
                  "|---:|" + "---:|" * 11]
        for r in rows:
            tets = r.get("cells") or 5 * r["spec"]["n"] ** 3
            lines.append(f"| {tets:,} | " + " | ".join(result_cells(r)) + " |")
        declined = [r for r in rows if "first" in r and r["first"].get("declined_record_bytes")]
        for r in declined:
            tets = r.get("cells") or 5 * r["spec"]["n"] ** 3
            lines += ["", f"At {tets:,} tets ME declined its records "
                      f"({r['first']['declined_record_bytes'] / 2**30:.2f} GiB, more than "
                      "`RecordMemoryLimit` allowed: by default three quarters of the memory "
                      "then available): it walked the mesh's own arrays, as EME does."]
    lines += scaling_lines(doc)
    if doc.get("notes"):
        lines += ["", "## Notes", ""] + [f"- {note}" for note in doc["notes"]]
    if doc.get("image"):
        lines += ["", f"## The {doc['image']['cells']:,}-tetrahedron image", "",
                  f"meray EME, later frame, {cfg['size']}² over black:", "",
                  f"![meray EME, {doc['image']['cells']:,} tetrahedra]({doc['image']['file']})"]
    lines.append("")
    with open(os.path.join(out_dir, "scale.md"), "w") as f:
        f.write("\n".join(lines))
    with open(os.path.join(out_dir, "scale.json"), "w") as f:
        json.dump(doc, f, indent=1)


def build_parser():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mesh-worker", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--n", type=int, nargs="+", default=None,
                        help="cells per axis of the meshes, 5 n³ tets (default 60 160)")
    parser.add_argument("--size", type=int, default=None, help="image side (default 1024)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--preint-size", type=int, default=128)
    parser.add_argument("--function", choices=("dense", "sparse", "sparse10"), default="dense",
                        help="meray bench's transfer function (default dense)")
    parser.add_argument("--renderers", nargs="+", choices=RENDERERS, default=RENDERERS)
    parser.add_argument("--memory-limit", type=float, default=20.0,
                        help="kill a worker beyond this RSS, GiB (default 20)")
    parser.add_argument("--mesh-timeout", type=float, default=10.0, help="minutes (default 10)")
    parser.add_argument("--meray-timeout", type=float, default=20.0, help="minutes (default 20)")
    parser.add_argument("--vtk-timeout", type=float, default=25.0,
                        help="minutes, VTK Bunyk (default 25)")
    parser.add_argument("--zsweep-timeout", type=float, default=20.0, help="minutes (default 20)")
    parser.add_argument("--quick", action="store_true",
                        help="smoke test: n = 4 and 6, 64², output in a temporary folder")
    parser.add_argument("--note", action="append", default=[], help="a note for the report")
    parser.add_argument("--output-dir", default=None, help="default <repository>/docs")
    parser.add_argument("--from-json", metavar="JSON",
                        help="rewrite scale.md from scale.json or scale.partial.json")
    return parser


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    if args.mesh_worker is not None:
        benchtools.emit_result(mesh_worker(args.mesh_worker))
        return 0
    if args.from_json:
        with open(args.from_json) as f:
            doc = json.load(f)
        doc["notes"] = doc.get("notes", []) + args.note
        out_dir = args.output_dir or os.path.dirname(os.path.abspath(args.from_json))
        write_report(doc, out_dir)
        print(f"scale_benchmark: rewrote {out_dir}/scale.md from {args.from_json}")
        return 0
    if any(r.startswith("vtk-") for r in args.renderers):
        try:
            status = benchtools.rerun_under_xvfb([sys.executable, os.path.abspath(__file__)] + argv)
        except OSError as e:
            print(f"scale_benchmark: error: {e}", file=sys.stderr)
            return 1
        if status is not None:
            return status

    args.n = args.n or ([4, 6] if args.quick else [60, 160])
    args.size = args.size or (64 if args.quick else 1024)
    args.output_dir = args.output_dir or (tempfile.mkdtemp(prefix="meray-scale-") if args.quick
                                          else benchtools.docs_dir())
    os.makedirs(args.output_dir, exist_ok=True)
    build_dir = benchtools.build_dir()
    site = benchtools.site_dir()
    env = benchtools.worker_env()
    doc = {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "command": "PYTHONPATH=build/lib/python3/dist-packages:build/lib /usr/bin/python3 "
                   "scripts/scale_benchmark.py" + "".join(" " + shlex.quote(a) for a in argv),
        "machine": benchtools.machine_description(),
        "build": benchtools.build_description(build_dir) if build_dir else {},
        "loadavg_start": os.getloadavg()[0],
        "config": {"n": args.n, "size": args.size, "threads": args.threads,
                   "function": args.function,
                   "preint_size": args.preint_size, "renderers": args.renderers,
                   "memory_limit_gib": args.memory_limit,
                   "timeouts_min": {"mesh": args.mesh_timeout, "meray": args.meray_timeout,
                                    "vtk": args.vtk_timeout, "zsweep": args.zsweep_timeout}},
        "notes": list(args.note), "meshes": [], "runs": [],
    }
    partial = os.path.join(args.output_dir, "scale.partial.json")

    def save():
        doc["total_seconds"] = time.perf_counter() - START
        doc["loadavg_end"] = os.getloadavg()[0]
        with open(partial, "w") as f:
            json.dump(doc, f, indent=1)

    log(f"scale_benchmark: n = {', '.join(map(str, args.n))}, {args.size}², "
        f"{', '.join(args.renderers)}; meray from {site}; output in {args.output_dir}")
    measure(args, doc, env, save)
    big = [r for r in doc["runs"] if r["spec"]["renderer"] == BASE and "error" not in r
           and r["spec"]["n"] == max(args.n)]
    if big:
        doc["image"] = {"file": "scale.png", "cells": big[0]["cells"]}
    save()
    write_report(doc, args.output_dir)
    os.remove(partial)
    failed = [r for r in doc["runs"] + doc["meshes"] if "error" in r]
    log(f"scale_benchmark: done, {len(doc['runs'])} measurements ({len(failed)} failed or "
        f"stopped); wrote {args.output_dir}/scale.md, scale.json"
        + (", scale.png" if big else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
