#!/usr/bin/python3
"""How exactly ParaView's MPI volume rendering reproduces the serial picture at the seams
between ranks, for each unstructured-grid volume mapper of the Volume representation.

Every scene (scripts/paraview_seams_scene.py: worst, limb, hex, comb) is rendered by one
pvbatch run per number of ranks, serial (plain `bin/meray pvbatch`) and `--np N`, each run
drawing every mapper in turn from the same fixed camera with the same fixed transfer functions
(2-point RGB colour, opacity 0 -> 1 over the array's range), FXAA off, black background. Each
parallel image is compared with the same mapper's serial image: max |difference| over pixels and
channels and its mean (in 1/255), the pixels off by more than 2/255 and where they are: the
boxes ParaView composited the ranks' images by (its k-d tree, read from the view's IceT pass)
give the cut faces between ranks, projected into the image with the run's camera; a pixel is on
a seam when it lies within SEAM_BAND pixels of such a projection. Also the wall time of every
pvbatch run.

    MERAY_BUILD_DIR=build /usr/bin/python3 scripts/paraview_seams.py
        [--scenes worst limb hex comb] [--ranks 2 3 4] [--mappers ME-Ray ...] [--size 400]
        [--output-dir docs] [--work DIR]
    ... --quick                        # smoke test: worst, N = 2, 160², a temporary folder
    ... --from-json docs/paraview_seams.json   # rewrite the report (and figure) only

Writes OUTPUT/paraview_seams.json (every figure), paraview_seams.md (the report; its first
line is the command) and paraview_seams.png (the worst case: serial, 2 ranks and the
differences x 10 per mapper). The images stay in --work (default a folder in the system's
temporary directory), which the figure is redrawn from. MERAY_BUILD_DIR (default build) is the
build tree whose plugin pvbatch loads; PYTHONPATH and PYTHONHOME are not passed to pvbatch
(they would load Debian's VTK 9.1 into ParaView). This driver reads the screenshots and the
machine's figures with that build tree's meray package (meray.render, meray.benchtools).
"""
import argparse
import datetime
import json
import os
import platform
import re
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# The build tree pvbatch's plugin comes from also holds the meray package; appended, so that a
# PYTHONPATH naming one still wins.
_BUILD = Path(os.environ.get("MERAY_BUILD_DIR", "build"))
sys.path.append(str((_BUILD if _BUILD.is_absolute() else ROOT / _BUILD)
                    / "lib" / "python3" / "dist-packages"))
from meray import benchtools  # noqa: E402
from meray.render import read_png  # noqa: E402

SCENE_SCRIPT = ROOT / "scripts" / "paraview_seams_scene.py"
SCENES = ["worst", "limb", "hex", "comb"]
MAPPERS = ["ME-Ray", "Projected tetra", "Z sweep", "Resample To Image", "Bunyk ray cast"]
# Measured in /work/shared/PARAVIEW.md: a deterministic opaque wedge at 2 ranks. Rendered all
# the same (it costs a second), and marked in the report.
KNOWN_BROKEN = {"Bunyk ray cast": "known broken in parallel"}
THRESHOLD = 2.0  # bytes: what a pixel may differ by from rounding alone
SEAM_BAND = 3.0  # pixels either side of a projected cut face
RUN_TIMEOUT = 900.0  # seconds for one pvbatch run (all mappers)
REPORT_NAME = "paraview_seams"
ANSI = re.compile(r"\x1b\[[0-9;]*m")  # vtkLogger colours its lines
START = time.perf_counter()


def log(text):
    print(text, flush=True)


def clock(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 60:d}:{seconds % 60:02d}"


# --------------------------------------------------------------------------------------------
# Running the scenes
# --------------------------------------------------------------------------------------------

def pvbatch(scene, ranks, mappers, size, prefix):
    """One pvbatch run of `scene` on `ranks` ranks (1: serial, without --np); returns
    (record or None, wall seconds, error text or None)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["MERAY_BUILD_DIR"] = os.environ.get("MERAY_BUILD_DIR", "build")
    np_args = ["--np", str(ranks)] if ranks > 1 else []
    command = [str(ROOT / "bin" / "meray"), "pvbatch", *np_args, str(SCENE_SCRIPT),
               "--scene", scene, "--out", str(prefix), "--size", str(size), str(size),
               "--mappers", *mappers]
    json_path = Path(f"{prefix}.json")
    json_path.unlink(missing_ok=True)
    start = time.perf_counter()
    try:
        result = subprocess.run(command, env=env, capture_output=True, text=True,
                                timeout=RUN_TIMEOUT)
    except subprocess.TimeoutExpired:
        return None, time.perf_counter() - start, f"no result after {RUN_TIMEOUT:.0f} s"
    wall = time.perf_counter() - start
    if result.returncode != 0 or not json_path.exists():
        tail = "\n".join(result.stderr.strip().splitlines()[-12:])
        return None, wall, f"pvbatch exited with {result.returncode}: {tail}"
    record = json.loads(json_path.read_text())
    record["warnings"] = sorted({ANSI.sub("", line).split("|", 1)[-1].strip()[:200]
                                 for line in result.stderr.splitlines()
                                 if "WARN|" in line or "ERR|" in line})
    return record, wall, None


def render_run(scene, ranks, mappers, size, work):
    """pvbatch with all mappers; when that run fails, every mapper on its own (one mapper that
    crashes pvbatch must not take the others' images with it), and a failed run once again
    (Xvfb and MPI start-up fail now and then on a loaded machine)."""
    prefix = work / f"{scene}-np{ranks}"
    record, wall, error = pvbatch(scene, ranks, mappers, size, prefix)
    if record is not None or len(mappers) == 1:
        if record is None:
            log(f"    failed ({error.splitlines()[0]}); once more")
            record, more, error = pvbatch(scene, ranks, mappers, size, prefix)
            wall += more
        return record, wall, error, [wall]
    log(f"    the run with all mappers failed ({error.splitlines()[0]}): each on its own")
    merged, walls, errors = None, [wall], {}
    for mapper in mappers:
        one = work / f"{scene}-np{ranks}-{mapper.replace(' ', '_')}"
        rec, seconds, err = pvbatch(scene, ranks, [mapper], size, one)
        if rec is None:
            rec, more, err = pvbatch(scene, ranks, [mapper], size, one)
            seconds += more
        walls.append(seconds)
        if rec is None:
            errors[mapper] = err
            continue
        if merged is None:
            merged = rec
        else:
            merged["mappers"].update(rec["mappers"])
    if merged is not None:
        for mapper, err in errors.items():
            merged["mappers"][mapper] = {"error": err}
    return merged, sum(walls), (error if merged is None else None), walls


def read_rgb(path):
    """A screenshot as float bytes, (h, w, 3), rows top first."""
    return read_png(path)[..., :3].astype(np.float64)


# --------------------------------------------------------------------------------------------
# Where the seams are
# --------------------------------------------------------------------------------------------

def cut_faces(boxes, data_bounds, eps=1e-9):
    """The faces two ranks' boxes share, within the data's bounds (ranks without data stretch
    ParaView's k-d tree domain to an empty data set's bounds, e.g. z from 1 when the data
    starts at 23): axis, position, the ranks, the face's bounds."""
    faces = []
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            a, b = boxes[i], boxes[j]
            for axis in range(3):
                if abs(a[2 * axis + 1] - b[2 * axis]) < eps:
                    low, high, at = i, j, a[2 * axis + 1]
                elif abs(b[2 * axis + 1] - a[2 * axis]) < eps:
                    low, high, at = j, i, b[2 * axis + 1]
                else:
                    continue
                face = []
                for other in range(3):
                    if other == axis:
                        face += [at, at]
                    else:
                        face += [max(a[2 * other], b[2 * other], data_bounds[2 * other]),
                                 min(a[2 * other + 1], b[2 * other + 1],
                                     data_bounds[2 * other + 1])]
                if all(face[2 * k + 1] - face[2 * k] > eps for k in range(3) if k != axis):
                    faces.append({"axis": "xyz"[axis], "at": at, "ranks": [low, high],
                                  "bounds": face})
    return faces


def project(points, camera, size):
    """World points (n, 3) to continuous image coordinates (n, 2): x to the right, y down, in
    pixels, (0, 0) the top left corner of the image; as vtkCamera (vertical view angle)."""
    w, h = size
    position = np.asarray(camera["position"], dtype=np.float64)
    direction = np.asarray(camera["focal_point"], dtype=np.float64) - position
    direction /= np.linalg.norm(direction)
    right = np.cross(direction, np.asarray(camera["view_up"], dtype=np.float64))
    right /= np.linalg.norm(right)
    up = np.cross(right, direction)
    rel = np.asarray(points, dtype=np.float64) - position
    x, y, z = rel @ right, rel @ up, rel @ direction
    if camera["parallel_projection"]:
        half = camera["parallel_scale"]
        ndc_x, ndc_y = x / (half * w / h), y / half
    else:
        half = np.tan(np.radians(camera["view_angle"]) / 2.0)
        ndc_x, ndc_y = x / (z * half * w / h), y / (z * half)
    return np.stack([(ndc_x + 1.0) / 2.0 * w, (1.0 - ndc_y) / 2.0 * h], axis=1)


def face_outline(face, camera, size):
    """The projection of a cut face (a rectangle) into the image: its 4 corners in order."""
    axis = "xyz".index(face["axis"])
    others = [k for k in range(3) if k != axis]
    b = face["bounds"]
    corners = []
    for u, v in ((0, 0), (1, 0), (1, 1), (0, 1)):
        p = [0.0, 0.0, 0.0]
        p[axis] = face["at"]
        p[others[0]] = b[2 * others[0] + u]
        p[others[1]] = b[2 * others[1] + v]
        corners.append(p)
    return project(np.array(corners), camera, size)


def seam_distance(faces, camera, size):
    """Each pixel's distance (pixels) from the nearest projected cut face (0 inside one);
    None without faces (serial, or nothing composited)."""
    if not faces:
        return None
    from matplotlib.path import Path as Polygon

    w, h = size
    cols, rows = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    centres = np.stack([cols.ravel(), rows.ravel()], axis=1)
    best = np.full(len(centres), np.inf)
    for face in faces:
        outline = face_outline(face, camera, size)
        for k in range(4):
            a, b = outline[k], outline[(k + 1) % 4]
            ab = b - a
            t = np.clip(((centres - a) @ ab) / max(ab @ ab, 1e-12), 0.0, 1.0)
            d = np.linalg.norm(centres - (a + t[:, None] * ab), axis=1)
            best = np.minimum(best, d)
        # A face seen at an angle covers an area, inside which the distance is 0.
        inside = Polygon(outline).contains_points(centres)
        best[inside] = 0.0
    return best.reshape(h, w)


def edge_on(face, camera, tol=1e-6):
    """Whether the view direction lies in the face's plane (the face projects to a line)."""
    axis = "xyz".index(face["axis"])
    direction = np.asarray(camera["focal_point"]) - np.asarray(camera["position"])
    direction = direction / np.linalg.norm(direction)
    if abs(direction[axis]) > tol:
        return False
    return bool(camera["parallel_projection"] or
                abs(camera["position"][axis] - face["at"]) < tol * max(1.0, abs(face["at"])))


def compare(image, serial, distance):
    """The figures of one parallel image against its serial image."""
    diff = np.abs(image - serial)
    per_pixel = diff.max(axis=2)
    off = per_pixel > THRESHOLD
    rows, cols = np.nonzero(off)
    figures = {
        "max": float(diff.max()),
        "mean": float(diff.mean()),
        "pixels_over": int(off.sum()),
        "bbox": ([int(rows.min()), int(rows.max()), int(cols.min()), int(cols.max())]
                 if off.any() else None),
    }
    if distance is not None:
        near = distance <= SEAM_BAND
        figures["pixels_over_on_seams"] = int((off & near).sum())
        figures["pixels_over_elsewhere"] = int((off & ~near).sum())
        figures["max_elsewhere"] = float(per_pixel[~near].max()) if (~near).any() else 0.0
        figures["farthest_px"] = float(distance[off].max()) if off.any() else None
    return figures


# --------------------------------------------------------------------------------------------
# What was measured, where
# --------------------------------------------------------------------------------------------

def machine():
    # The keys this report has always had (nproc, not benchtools' cores): older JSON still reads.
    info = {"hostname": platform.node(), "kernel": platform.release(), "nproc": os.cpu_count()}
    cpu = benchtools.cpu_info()
    if "cpu_model" in cpu:
        info["cpu_model"] = cpu["cpu_model"]
    try:
        info["memory_gib"] = round(benchtools.meminfo()["MemTotal"] / benchtools.GIB, 1)
    except (OSError, KeyError):
        pass
    return info


def git(*args):
    # Not strip(): a porcelain status line starts with a blank.
    return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True,
                          text=True).stdout.rstrip("\n")


def build_info():
    build = os.environ.get("MERAY_BUILD_DIR", "build")
    folder = Path(build) if Path(build).is_absolute() else ROOT / build
    plugin = folder / "paraview" / "lib" / "paraview-5.11" / "plugins" / "MERay" / "MERay.so"
    info = {"build_dir": build}
    for name, path in (("plugin", plugin), ("plugin_filters_library",
                                            plugin.parent / "libmerayFilters-pv5.11.so")):
        if path.exists():
            info[name + "_mtime"] = datetime.datetime.fromtimestamp(
                path.stat().st_mtime).astimezone().isoformat(timespec="seconds")
    if "plugin_mtime" in info:
        # A build older than HEAD need not hold HEAD's code: say so in the report.
        info["newer_commits"] = git("log", f"--since={info['plugin_mtime']}",
                                    "--format=%h").split()
    return info


# --------------------------------------------------------------------------------------------
# The measurement
# --------------------------------------------------------------------------------------------

def measure(args, doc, work, save):
    runs = [(scene, ranks) for scene in args.scenes for ranks in [1] + args.ranks]
    done_seconds = []
    for k, (scene, ranks) in enumerate(runs, 1):
        what = "serial" if ranks == 1 else f"{ranks} ranks"
        log(f"[{k}/{len(runs)}] {scene}, {what}: {', '.join(args.mappers)}")
        record, wall, error, walls = render_run(scene, ranks, args.mappers, args.size, work)
        done_seconds.append(wall)
        entry = doc["scenes"].setdefault(scene, {"runs": {}})
        run = {"ranks": ranks, "wall_seconds": wall, "pvbatch_wall_seconds": walls}
        if record is None:
            run["error"] = error
            log(f"    failed after {wall:.1f} s: {error}")
        else:
            if ranks == 1:
                for key in ("description", "array", "range", "unit_distance", "bounds",
                            "input_cells", "input_cell_types", "camera", "size", "available"):
                    entry[key] = record.get(key)
            run["ranks_reported"] = record["ranks"]
            run["boxes"] = record["boxes"]
            run["faces"] = cut_faces(record["boxes"], record["bounds"])
            serial = entry["runs"].get("1", {})
            run["input_digest"] = record.get("input_digest")
            run["same_mesh_as_serial"] = (ranks == 1 or run["input_digest"] ==
                                          serial.get("input_digest"))
            if not run["same_mesh_as_serial"]:
                log("    warning: this run's mesh is not the serial run's")
            for face in run["faces"]:
                face["edge_on"] = edge_on(face, record["camera"])
            run["warnings"] = record["warnings"]
            run["mappers"] = record["mappers"]
            analyse(entry, run, record)
        entry["runs"][str(ranks)] = run
        save()
        left = (len(runs) - k) * sum(done_seconds) / len(done_seconds)
        log(f"    {wall:.1f} s wall (elapsed {clock(time.perf_counter() - START)}, "
            f"about {clock(left)} left)")


def analyse(entry, run, record):
    """Each mapper's image of a parallel run against the serial run's image of that mapper."""
    serial = entry["runs"].get("1")
    if run["ranks"] == 1 or serial is None or "mappers" not in serial:
        for mapper, m in run["mappers"].items():
            if "error" not in m:
                log(f"    {mapper}: {m['render_seconds']:.2f} s render")
        return
    distance = seam_distance(run["faces"], record["camera"], record["size"])
    if distance is not None:
        run["seam_area_fraction"] = float((distance <= SEAM_BAND).mean())
    for mapper, m in run["mappers"].items():
        s = serial["mappers"].get(mapper, {})
        if "error" in m or "png" not in s:
            log(f"    {mapper}: {m.get('error', 'no serial image to compare with')}")
            continue
        m["vs_serial"] = compare(read_rgb(m["png"]), read_rgb(s["png"]), distance)
        f = m["vs_serial"]
        where = ""
        if "pixels_over_on_seams" in f:
            where = (f" ({f['pixels_over_on_seams']} within {SEAM_BAND:g} px of a seam, "
                     f"{f['pixels_over_elsewhere']} elsewhere)")
        log(f"    {mapper}: max {f['max']:.0f}, mean {f['mean']:.3f}, "
            f"{f['pixels_over']} px > {THRESHOLD:g}{where}; {m['render_seconds']:.2f} s render")


# --------------------------------------------------------------------------------------------
# The report
# --------------------------------------------------------------------------------------------

def cell(run, mapper):
    if run is None:
        return "–"
    if "error" in run:
        return "run failed"
    m = run["mappers"].get(mapper)
    if m is None:
        return "–"
    if "error" in m:
        return "failed"
    f = m.get("vs_serial")
    if f is None:
        return "–"
    return f"{f['max']:.0f} / {f['mean']:.3f} / {f['pixels_over']}"


def where_cell(run, mapper):
    m = (run or {}).get("mappers", {}).get(mapper, {})
    f = m.get("vs_serial")
    if f is None:
        return "–"
    if not f["pixels_over"]:
        return "none"
    r0, r1, c0, c1 = f["bbox"]
    text = f"rows {r0}–{r1}, cols {c0}–{c1}"
    if "pixels_over_on_seams" in f:
        text += (f"; {f['pixels_over_on_seams']} on / {f['pixels_over_elsewhere']} off seams, "
                 f"farthest {f['farthest_px']:.0f} px")
    return text


def describe_cuts(run, data_bounds):
    """The cut planes of a run, e.g. 'x = 1.519; y = 2.804 (x < 1.519)'."""
    if not run or "faces" not in run:
        return "–"
    planes = {}
    for face in run["faces"]:
        planes.setdefault((face["axis"], round(face["at"], 6)), []).append(face)
    boxes = run["boxes"]
    whole = ([max(min(b[2 * k] for b in boxes), data_bounds[2 * k]) for k in range(3)],
             [min(max(b[2 * k + 1] for b in boxes), data_bounds[2 * k + 1]) for k in range(3)])
    # The boxes hold float32 coordinates, the data's bounds doubles.
    tol = 1e-6 * max(whole[1][k] - whole[0][k] for k in range(3))
    parts = []
    for (axis, at), faces in sorted(planes.items()):
        lo = [min(f["bounds"][2 * k] for f in faces) for k in range(3)]
        hi = [max(f["bounds"][2 * k + 1] for f in faces) for k in range(3)]
        # A plane that does not cut the whole domain: where it does.
        limits = []
        for k, name in enumerate("xyz"):
            if name == axis:
                continue
            if lo[k] > whole[0][k] + tol:
                limits.append(f"{name} > {lo[k]:.4g}")
            if hi[k] < whole[1][k] - tol:
                limits.append(f"{name} < {hi[k]:.4g}")
        view = "edge-on" if all(f["edge_on"] for f in faces) else "seen at an angle"
        parts.append(f"{axis} = {at:.4g}" + (f" ({', '.join(limits)})" if limits else "")
                     + f", {view}")
    return "; ".join(parts) if parts else "none"


def write_report(doc, out_dir):
    lines = [f"`{doc['command']}`", "",
             f"Measured at commit `{doc['commit']}`"
             + f", plugin from `{doc['build']['build_dir']}`"
             + (f" (MERay.so built {doc['build']['plugin_mtime']})"
                if doc["build"].get("plugin_mtime") else "")
             + (f"; commits newer than that build: "
                + ", ".join(f"`{c}`" for c in doc["build"]["newer_commits"])
                if doc["build"].get("newer_commits") else "")
             + (f"; the working tree had {len(doc['tracked_changes'])} changed tracked files "
                "at the time (not necessarily in that build: "
                + ", ".join(f"`{p}`" for p in doc["tracked_changes"]) + ")"
                if doc.get("tracked_changes") else "")
             + f", {doc['date']}. Machine: {doc['machine'].get('cpu_model', '?')}, "
             f"nproc {doc['machine'].get('nproc')}, {doc['machine'].get('memory_gib', '?')} GiB, "
             f"load average {doc['loadavg_start']:.1f} at the start and "
             f"{doc.get('loadavg_end', 0.0):.1f} at the end (runs with more ranks than cores "
             "oversubscribe them). Total "
             f"{clock(doc.get('total_seconds', 0.0))} (min:s).", "",
             "Each parallel image against the same mapper's serial image (ParaView 5.11 "
             "pvbatch, `--np N`), "
             f"{doc['size']}² px, FXAA off, black background, fixed camera, 2-point RGB colour "
             "and a 0 → 1 opacity ramp over the array's range (not discretised). A cell reads "
             "*max / mean / pixels*: the largest difference over pixels and channels, the mean "
             f"over pixels and channels (in 1/255), and the pixels off by more than "
             f"{THRESHOLD:g}/255 in some channel. A seam is the projection of a face two ranks' "
             "boxes share (ParaView's k-d tree, read from the view's ordered-compositing "
             f"helper); *on* a seam means within {SEAM_BAND:g} px of one. "
             + "; ".join(f"{m}: {why}" for m, why in KNOWN_BROKEN.items()
                         if m in doc["mappers"]) + ".", ""]
    if doc.get("notes"):
        lines += [f"Note: {note}" for note in doc["notes"]] + [""]
    for scene in doc["scenes_order"]:
        entry = doc["scenes"].get(scene)
        if entry is None:
            continue
        runs = entry["runs"]
        lines += [f"## {scene}", "", f"{entry.get('description', '')}; "
                  f"{entry.get('input_cells', '?')} input cells "
                  f"(VTK types {entry.get('input_cell_types')}), array range "
                  f"{fmt_range(entry.get('range'))}, unit distance "
                  f"{entry.get('unit_distance', 0):.4g}, "
                  + camera_text(entry.get("camera")) + ".", ""]
        pieces = delivered_text(runs.get("1"))
        if pieces:
            lines += [pieces, ""]
        header = [f"N = {n}" for n in doc["ranks"]]
        lines += ["| mapper | " + " | ".join(header) + " |",
                  "| --- |" + " --- |" * len(header)]
        for mapper in doc["mappers"]:
            label = mapper + (f" ({KNOWN_BROKEN[mapper]})" if mapper in KNOWN_BROKEN else "")
            lines.append(f"| {label} | "
                         + " | ".join(cell(runs.get(str(n)), mapper) for n in doc["ranks"])
                         + " |")
        lines += ["", f"Where the pixels off by more than {THRESHOLD:g}/255 are (bounding box "
                  "in image rows and columns, top left 0; on / off the seams):", "",
                  "| mapper | " + " | ".join(header) + " |",
                  "| --- |" + " --- |" * len(header)]
        for mapper in doc["mappers"]:
            lines.append(f"| {mapper} | "
                         + " | ".join(where_cell(runs.get(str(n)), mapper)
                                      for n in doc["ranks"]) + " |")
        lines += ["", f"| ranks | cut planes (the k-d tree's boxes) | image within "
                  f"{SEAM_BAND:g} px of a seam | rank 0's cells out of its box by | pvbatch wall "
                  "s | render s per mapper (rank 0, first render: the first mapper's includes "
                  "the redistribution) |", "| --- | --- | --- | --- | --- | --- |"]
        for n in [1] + doc["ranks"]:
            run = runs.get(str(n))
            if run is None:
                continue
            times = ", ".join(f"{m} {v['render_seconds']:.2f}"
                              for m, v in run.get("mappers", {}).items() if "render_seconds" in v)
            area = run.get("seam_area_fraction")
            mesh = "" if run.get("same_mesh_as_serial", True) else " (not the serial mesh!)"
            lines.append(f"| {'serial' if n == 1 else n}{mesh} | "
                         f"{describe_cuts(run, entry['bounds']) if n > 1 else '–'} | "
                         f"{'–' if area is None else f'{100 * area:.1f} %'} | "
                         f"{overhang_text(run, entry) if n > 1 else '–'} | "
                         f"{run['wall_seconds']:.1f} | {times or run.get('error', '')} |")
        warnings = sorted({w for run in runs.values() for w in run.get("warnings", [])})
        if warnings:
            lines += ["", "ParaView's warnings and errors in these runs: "
                      + "; ".join(f"`{w}`" for w in warnings[:8]) + "."]
        lines.append("")
    if doc.get("figure"):
        lines += [f"![worst case]({doc['figure']})", "",
                  f"`{doc['figure']}`: {doc.get('figure_caption', '')}", ""]
    (Path(out_dir) / f"{REPORT_NAME}.md").write_text("\n".join(lines))


def overhang_text(run, entry):
    """How far rank 0's cells reach out of its k-d tree box (the boundary cells ParaView gives
    to one rank by their centres), per axis; in pixels too for a parallel projection."""
    boxes = run.get("boxes") or []
    piece = next((m["delivered_piece_rank0"] for m in run.get("mappers", {}).values()
                  if (m.get("delivered_piece_rank0") or {}).get("class") == "vtkUnstructuredGrid"),
                 None)
    if not boxes or piece is None:
        return "–"
    box, bounds = boxes[0], piece["bounds"]
    data = entry.get("bounds") or bounds
    tiny = 1e-6 * max(data[2 * k + 1] - data[2 * k] for k in range(3))
    out = {name: max(box[2 * k] - bounds[2 * k], bounds[2 * k + 1] - box[2 * k + 1], 0.0)
           for k, name in enumerate("xyz")}
    camera = entry.get("camera") or {}
    per_unit = (entry["size"][1] / (2.0 * camera["parallel_scale"])
                if camera.get("parallel_projection") else None)
    return ", ".join(f"{name} {value:.3g}" + (f" ({value * per_unit:.0f} px)" if per_unit else "")
                     for name, value in out.items() if value > tiny) or "0"


def fmt_range(values):
    return f"[{values[0]:.4g}, {values[1]:.4g}]" if values else "?"


def camera_text(camera):
    if not camera:
        return "camera ?"
    d = np.asarray(camera["focal_point"]) - np.asarray(camera["position"])
    d = d / np.linalg.norm(d)
    kind = (f"parallel projection (scale {camera['parallel_scale']:.4g})"
            if camera["parallel_projection"] else f"perspective ({camera['view_angle']:g}°)")
    return (f"{kind}, looking along ({d[0]:.3f}, {d[1]:.3f}, {d[2]:.3f}) at "
            f"({', '.join(f'{v:.4g}' for v in camera['focal_point'])}), view up "
            f"({', '.join(f'{v:.3g}' for v in camera['view_up'])})")


def delivered_text(serial):
    """What the representation hands each mapper in serial (it may tetrahedralise)."""
    if not serial or "mappers" not in serial:
        return ""
    parts = []
    for mapper, m in serial["mappers"].items():
        piece = m.get("delivered_piece_rank0")
        if piece:
            parts.append(f"{mapper}: {piece['cells']} cells of VTK types "
                         f"{', '.join(piece['cell_types'])} ({piece['class']})")
    return "What the Volume representation gives the mappers: " + "; ".join(parts) + "."


def plot(doc, out_dir):
    """Serial | N=2 | |difference| x 10 (and at the largest N) for every mapper of the worst
    case (or the first scene), the seams outlined."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scene = "worst" if "worst" in doc["scenes"] else doc["scenes_order"][0]
    entry = doc["scenes"][scene]
    serial = entry["runs"].get("1", {})
    shown = [n for n in (doc["ranks"][0], doc["ranks"][-1]) if str(n) in entry["runs"]]
    shown = sorted(set(shown))
    mappers = [m for m in doc["mappers"]
               if "png" in serial.get("mappers", {}).get(m, {})
               and Path(serial["mappers"][m]["png"]).exists()]
    if not mappers or not shown:
        return None
    first = shown[0]
    columns = 2 + len(shown)
    fig, axes = plt.subplots(len(mappers), columns, figsize=(2.7 * columns, 2.8 * len(mappers)),
                             squeeze=False)
    for row, mapper in enumerate(mappers):
        reference = read_rgb(serial["mappers"][mapper]["png"])
        panels = [(reference, f"{mapper}: serial", None)]
        for n in shown:
            run = entry["runs"][str(n)]
            m = run.get("mappers", {}).get(mapper, {})
            if "png" not in m or not Path(m["png"]).exists():
                panels.append((None, f"{n} ranks: no image", None))
                continue
            image = read_rgb(m["png"])
            if n == first:
                panels.append((image, f"{n} ranks", None))
            f = m.get("vs_serial", {})
            panels.append((np.clip(np.abs(image - reference) * 10.0, 0, 255),
                           f"|{n} ranks − serial| × 10\nmax {f.get('max', 0):.0f}, "
                           f"{f.get('pixels_over', 0)} px > {THRESHOLD:g}", run))
        for col, (img, title, run) in enumerate(panels[:columns]):
            ax = axes[row][col]
            ax.set_title(title, fontsize=8)
            ax.axis("off")
            if img is None:
                continue
            ax.imshow(img.astype(np.uint8), interpolation="nearest")
            if run is not None:
                for face in run.get("faces", []):
                    outline = face_outline(face, entry["camera"], entry["size"])
                    closed = np.vstack([outline, outline[:1]])
                    ax.plot(closed[:, 0] - 0.5, closed[:, 1] - 0.5, color="cyan", lw=0.5,
                            ls=":", alpha=0.8)
                ax.set_xlim(-0.5, entry["size"][0] - 0.5)
                ax.set_ylim(entry["size"][1] - 0.5, -0.5)
    fig.suptitle(f"{scene}: {entry.get('description', '')}\ncommit {doc['commit']}, "
                 f"plugin from {doc['build']['build_dir']}; the seams dotted", fontsize=8)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.3 / fig.get_figheight()))
    path = Path(out_dir) / f"{REPORT_NAME}.png"
    fig.savefig(path, dpi=80)
    plt.close(fig)
    doc["figure"] = path.name
    doc["figure_caption"] = (f"the {scene} scene per mapper: serial, {first} ranks, and the "
                             f"differences from serial × 10 at {', '.join(map(str, shown))} "
                             "ranks (bytes, clipped at 255), the projected cut faces dotted.")
    return path


def build_parser():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenes", nargs="+", choices=SCENES, default=None,
                        help="default all (quick: worst)")
    parser.add_argument("--ranks", type=int, nargs="+", default=None,
                        help="parallel runs to compare with serial (default 2 3 4; quick: 2)")
    parser.add_argument("--mappers", nargs="+", choices=MAPPERS, default=MAPPERS)
    parser.add_argument("--size", type=int, default=None,
                        help="image width and height (default 400; quick: 160)")
    parser.add_argument("--quick", action="store_true",
                        help="smoke test: worst, N = 2, 160², output in a temporary folder")
    parser.add_argument("--note", action="append", default=[], help="a note for the report")
    parser.add_argument("--output-dir", default=None,
                        help="default <repository>/docs (quick: a temporary folder)")
    parser.add_argument("--work", default=None,
                        help="the pvbatch images and records (default: in the temporary folder)")
    parser.add_argument("--from-json", metavar="JSON",
                        help="rewrite the report (and the figure, if the images are still "
                        "there) from paraview_seams.json or .partial.json")
    return parser


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    if args.from_json:
        doc = json.loads(Path(args.from_json).read_text())
        doc["notes"] = doc.get("notes", []) + args.note
        out_dir = Path(args.output_dir or Path(args.from_json).resolve().parent)
        out_dir.mkdir(parents=True, exist_ok=True)
        if plot(doc, out_dir) is None:
            log("paraview_seams: the images are gone: no figure")
        write_report(doc, out_dir)
        (out_dir / f"{REPORT_NAME}.json").write_text(json.dumps(doc, indent=1))
        log(f"paraview_seams: rewrote {out_dir}/{REPORT_NAME}.md from {args.from_json}")
        return 0
    if any(r < 2 for r in args.ranks or []):
        sys.exit("paraview_seams.py: --ranks are the parallel runs (2 or more); serial always runs")
    args.scenes = args.scenes or (["worst"] if args.quick else SCENES)
    args.ranks = sorted(set(args.ranks or ([2] if args.quick else [2, 3, 4])))
    args.size = args.size or (160 if args.quick else 400)
    out_dir = Path(args.output_dir or (tempfile.mkdtemp(prefix="meray-seams-") if args.quick
                                       else ROOT / "docs"))
    out_dir.mkdir(parents=True, exist_ok=True)
    work = Path(args.work or (out_dir / "images" if args.quick else
                              Path(tempfile.gettempdir()) / "meray-paraview-seams"))
    work.mkdir(parents=True, exist_ok=True)
    build = os.environ.get("MERAY_BUILD_DIR")
    doc = {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "command": (f"MERAY_BUILD_DIR={shlex.quote(build)} " if build else "")
        + "/usr/bin/python3 scripts/paraview_seams.py" + "".join(" " + shlex.quote(a)
                                                              for a in argv),
        "commit": benchtools.git_commit(str(ROOT)),
        "tracked_changes": [line[3:] for line in git("status", "--porcelain",
                                                     "-uno").splitlines()],
        "build": build_info(),
        "machine": machine(),
        "loadavg_start": os.getloadavg()[0],
        "size": args.size, "ranks": args.ranks, "mappers": args.mappers,
        "scenes_order": args.scenes, "threshold": THRESHOLD, "seam_band_px": SEAM_BAND,
        "known_broken": {m: why for m, why in KNOWN_BROKEN.items() if m in args.mappers},
        "work": str(work), "notes": list(args.note), "scenes": {},
    }
    partial = out_dir / f"{REPORT_NAME}.partial.json"

    def save():
        doc["total_seconds"] = time.perf_counter() - START
        doc["loadavg_end"] = os.getloadavg()[0]
        partial.write_text(json.dumps(doc, indent=1))

    log(f"paraview_seams: {', '.join(args.scenes)}; serial and {', '.join(map(str, args.ranks))} "
        f"ranks; {args.size}²; plugin from {doc['build']['build_dir']}; images in {work}; "
        f"report in {out_dir}")
    measure(args, doc, work, save)
    save()
    plot(doc, out_dir)
    write_report(doc, out_dir)
    (out_dir / f"{REPORT_NAME}.json").write_text(json.dumps(doc, indent=1))
    partial.unlink()
    failed = [f"{scene} N={n}" for scene, e in doc["scenes"].items()
              for n, run in e["runs"].items() if "error" in run]
    log(f"paraview_seams: done in {clock(doc['total_seconds'])}"
        + (f", failed runs: {', '.join(failed)}" if failed else "")
        + f"; wrote {out_dir}/{REPORT_NAME}.md, .json, .png")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
