#!/usr/bin/python3
"""Benchmark meray's ME/EME ray casters against VTK's unstructured-grid volume mappers.

Scenes: the tetrahedralised vtkRTAnalyticSource (n = 60: 1,080,000 tets) and the combustion
chamber (215,040 tets). Image sizes 512 and 1024. Renderers:

  meray-ME, meray-EME            vtkMERayVolumeMapper::RenderToImage (no window), 2 threads
  meray-ME-window, -EME-window   the same mapper inside an offscreen render window, 2 threads
  vtk-bunyk                      vtkUnstructuredGridVolumeRayCastMapper + Bunyk ray cast function,
                                 its default integrator (vtkUnstructuredGridPreIntegration for
                                 point scalars), AutoAdjustSampleDistances off, ISD 1, 2 threads
  vtk-bunyk-linear               the same with vtkUnstructuredGridLinearRayIntegrator (the optical
                                 model meray's default integrator computes exactly)
  vtk-zsweep                     vtkUnstructuredGridVolumeZSweepMapper (single-threaded), 512 only

Every measurement runs in a fresh worker process (this script with --worker): it loads the
scene, records its RSS, resets the peak-RSS counter (/proc/self/clear_refs), creates the mapper,
times the first frame (fresh mapper: preprocessing included) and a later frame (camera azimuth
+2 degrees), then reads the peak RSS (VmHWM). Repeats alternate the renderer order.

Writes <output-dir>/benchmarks.json, benchmarks.md and (with matplotlib) benchmarks.png.

    xvfb-run -a /usr/bin/python3 scripts/benchmark.py            # full run, writes docs/
    xvfb-run -a /usr/bin/python3 scripts/benchmark.py --quick    # smoke test (n=12, 64x64, 1 repeat)

Without a DISPLAY the script re-runs itself under `xvfb-run -a`.
"""

import argparse
import datetime
import json
import math
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

MERAY_RENDERERS = ["meray-ME", "meray-EME", "meray-ME-window", "meray-EME-window"]
VTK_RENDERERS = ["vtk-bunyk", "vtk-bunyk-linear", "vtk-zsweep"]
ALL_RENDERERS = MERAY_RENDERERS + VTK_RENDERERS
REFERENCE = "vtk-bunyk"

CAMERA_AZIMUTH = 30.0  # oblique view: azimuth and elevation applied to a +z view, then refit
CAMERA_ELEVATION = 20.0
VIEW_ANGLE = 30.0  # perspective
LATER_AZIMUTH_STEP = 2.0  # degrees between the first and the later frame
OPACITY_MAX = 1.0  # opacity ramp: 0 at the scalar minimum, OPACITY_MAX at the maximum ...
UNIT_DISTANCE_FRACTION = 0.25  # ... per ScalarOpacityUnitDistance = this * bounding-box diagonal


# --------------------------------------------------------------------------------------------
# Worker: one (scene, size, renderer) measurement in its own process.
# --------------------------------------------------------------------------------------------


def _proc_status():
    values = {}
    with open("/proc/self/status") as f:
        for line in f:
            key, _, rest = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                values[key] = int(rest.split()[0]) * 1024
    return values


def _reset_peak_rss():
    """Resets VmHWM to the current RSS (Linux >= 4.0); False when not possible."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def _trim_heap():
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def _cpu_seconds():
    import resource

    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


def default_build_dir():
    build = os.environ.get("MERAY_BUILD_DIR", "build")
    return build if os.path.isabs(build) else os.path.join(ROOT, build)


def _import_meray():
    build = os.environ.get("MERAY_BENCH_BUILD") or default_build_dir()
    sys.path.insert(0, os.path.join(build, "lib", "python3", "dist-packages"))
    import meray

    return meray


def load_scene(meray, scene, n):
    if scene == "rt":
        return meray.data.rt_analytic(n)
    if scene == "combustion":
        return meray.data.combustion_chamber()
    raise ValueError(f"unknown scene {scene}")


def scene_property(meray, grid):
    b = grid.GetBounds()
    diag = math.sqrt(sum((b[2 * i + 1] - b[2 * i]) ** 2 for i in range(3)))
    srange = grid.GetPointData().GetScalars().GetRange()
    prop = meray.default_property(
        srange, opacity=OPACITY_MAX, unit_distance=UNIT_DISTANCE_FRACTION * diag
    )
    return prop, srange, diag


def run_worker(spec):
    t_start = time.perf_counter()
    out = {"spec": spec}
    meray = _import_meray()
    out["meray_module"] = os.path.abspath(meray.merayFilters.__file__)
    from vtkmodules.vtkCommonCore import vtkFloatArray
    from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow, vtkVolume
    from vtkmodules.vtkRenderingVolume import (
        vtkUnstructuredGridLinearRayIntegrator,
        vtkUnstructuredGridVolumeRayCastMapper,
        vtkUnstructuredGridVolumeZSweepMapper,
    )
    import gc

    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy

    renderer = spec["renderer"]
    size = spec["size"]
    is_meray = renderer.startswith("meray")
    windowed = not (is_meray and not renderer.endswith("-window"))

    t = time.perf_counter()
    grid = load_scene(meray, spec["scene"], spec["n"])
    out["load_seconds"] = time.perf_counter() - t
    out["cells"] = grid.GetNumberOfCells()
    out["points"] = grid.GetNumberOfPoints()
    out["rss_after_load"] = _proc_status()["VmRSS"]
    bounds = grid.GetBounds()
    prop, srange, diag = scene_property(meray, grid)
    out["scalar_range"] = list(srange)
    out["unit_distance"] = UNIT_DISTANCE_FRACTION * diag

    camera = meray.fit_camera(
        bounds, azimuth=CAMERA_AZIMUTH, elevation=CAMERA_ELEVATION, view_angle=VIEW_ANGLE
    )
    if windowed:
        window = vtkRenderWindow()
        window.SetOffScreenRendering(1)
        window.SetSize(size, size)
        ren = vtkRenderer()
        ren.SetBackground(0.0, 0.0, 0.0)
        window.AddRenderer(ren)
        window.Render()  # creates the GL context: not part of any timed frame
        window.WaitForCompletion()
        ren.SetActiveCamera(camera)
    else:
        ren = vtkRenderer()  # only to reset the camera's clipping range; never rendered
        ren.SetActiveCamera(camera)
        rgba = vtkFloatArray()
        rgba.SetNumberOfComponents(4)
        rgba.SetNumberOfTuples(size * size)  # the output image, allocated before the baseline
        rgba.Fill(0.0)  # and touched, so that its pages are resident in the baseline RSS

    gc.collect()
    _trim_heap()
    out["rss_baseline"] = _proc_status()["VmRSS"]
    out["peak_reset"] = _reset_peak_rss()

    if is_meray:
        mapper = meray.vtkMERayVolumeMapper()
        mapper.SetMode(mapper.ME if "-ME" in renderer else mapper.EME)
        mapper.SetNumberOfThreads(spec["threads"])
        out["threads"] = spec["threads"]
    elif renderer.startswith("vtk-bunyk"):
        mapper = vtkUnstructuredGridVolumeRayCastMapper()
        mapper.SetAutoAdjustSampleDistances(0)
        mapper.SetImageSampleDistance(1.0)
        out["vtk_default_threads"] = mapper.GetNumberOfThreads()
        mapper.SetNumberOfThreads(spec["threads"])
        out["threads"] = mapper.GetNumberOfThreads()
        if renderer == "vtk-bunyk-linear":
            mapper.SetRayIntegrator(vtkUnstructuredGridLinearRayIntegrator())
    elif renderer == "vtk-zsweep":
        mapper = vtkUnstructuredGridVolumeZSweepMapper()
        out["threads"] = 1
    else:
        raise ValueError(f"unknown renderer {renderer}")
    mapper.SetInputData(grid)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    if windowed:
        ren.AddVolume(volume)

    def frame():
        c0, t0 = _cpu_seconds(), time.perf_counter()
        if windowed:
            window.Render()
            window.WaitForCompletion()
            ok = True
        else:
            ok = mapper.RenderToImage(volume, camera, size, size, rgba)
        wall, cpu = time.perf_counter() - t0, _cpu_seconds() - c0
        rec = {"seconds": wall, "cpu_seconds": cpu, "loadavg": os.getloadavg()[0]}
        if is_meray:
            if not ok:
                raise RuntimeError("RenderToImage failed: " + mapper.GetLastErrorMessage())
            rec.update(
                mapper_render_seconds=mapper.GetLastRenderSeconds(),
                mapper_preprocess_seconds=mapper.GetLastPreprocessSeconds(),
                mapper_setup_seconds=mapper.GetLastSetupSeconds(),
                mapper_ray_seconds=mapper.GetLastRaySeconds(),
                rays=mapper.GetLastRayCount(),
                entries=mapper.GetLastEntryCount(),
                steps=mapper.GetLastStepCount(),
                lost_rays=mapper.GetLastLostRayCount(),
                predicates=mapper.GetLastPredicateCount(),
                exact_predicates=mapper.GetLastExactPredicateCount(),
                error=mapper.GetLastErrorMessage(),
            )
        elif renderer.startswith("vtk-bunyk"):
            rec["mapper_time_to_draw"] = mapper.GetTimeToDraw()
        return rec

    first = frame()
    camera.Azimuth(LATER_AZIMUTH_STEP)
    camera.OrthogonalizeViewUp()
    ren.ResetCameraClippingRange(bounds)
    later = frame()
    status = _proc_status()
    out["rss_peak"] = status["VmHWM"]
    out["rss_end"] = status["VmRSS"]
    out["peak_delta_bytes"] = status["VmHWM"] - out["rss_baseline"]
    out["first"] = first
    out["later"] = later

    if is_meray:
        out["meray_bytes"] = {
            "neighbors": mapper.GetNeighborBytes(),
            "view_points": mapper.GetViewPointBytes(),
            "face_cache": mapper.GetFaceCacheBytes(),
            "entry_lists": mapper.GetEntryListBytes(),
            "copied_arrays": mapper.GetCopiedArrayBytes(),
            "auxiliary": mapper.GetAuxiliaryBytes(),
            "peak_topology": mapper.GetPeakTopologyBytes(),
        }
        out["cached_faces"] = mapper.GetCachedFaceCount()
        counts = [0] * 5
        if mapper.ComputeMeshStatistics(counts):
            out["mesh_statistics"] = dict(
                zip(["points", "boundary_points", "faces", "boundary_faces", "cells"], counts)
            )
    elif renderer.startswith("vtk-bunyk"):
        integrator = mapper.GetRayIntegrator()
        out["integrator"] = (
            integrator.GetClassName() if integrator else "default (chosen inside Render)"
        )

    # Image of the later frame (sanity check: every renderer should show about the same picture).
    if windowed:
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

        grab = vtkWindowToImageFilter()
        grab.SetInput(window)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.Update()
        pixels = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars()).astype(np.float64)
        rgb = pixels.reshape(-1, 3)
    else:
        img = vtk_to_numpy(rgba).reshape(-1, 4).astype(np.float64)
        rgb = np.clip(img[:, :3], 0.0, 1.0) * 255.0  # premultiplied, i.e. over black
        out["image_max_alpha"] = float(img[:, 3].max())
    out["image_mean"] = float(rgb.mean())
    out["image_coverage"] = float((rgb.max(axis=1) > 0.5).mean())
    out["worker_seconds"] = time.perf_counter() - t_start
    return out


# --------------------------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------------------------


def build_description(build_dir):
    """Where the measured meray build comes from: its source tree, commit and tracked changes."""
    info = {"build_dir": build_dir}
    try:
        with open(os.path.join(build_dir, "CMakeCache.txt")) as f:
            for line in f:
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    info["source_dir"] = line.split("=", 1)[1].strip()
                elif line.startswith("CMAKE_BUILD_TYPE:"):
                    info["build_type"] = line.split("=", 1)[1].strip()
    except OSError:
        pass
    src = info.get("source_dir")
    if src:
        try:
            git = ["git", "-C", src]
            info["commit"] = subprocess.run(
                git + ["rev-parse", "--short", "HEAD"], capture_output=True, text=True
            ).stdout.strip()
            info["tracked_changes"] = bool(
                subprocess.run(
                    git + ["status", "--porcelain", "-uno"], capture_output=True, text=True
                ).stdout.strip()
            )
        except OSError:
            pass
    return info


def machine_description():
    info = {"hostname": platform.node(), "kernel": platform.release(), "cores": os.cpu_count()}
    try:
        with open("/proc/cpuinfo") as f:
            text = f.read()
        for line in text.splitlines():
            if line.startswith("model name"):
                info["cpu_model"] = line.split(":", 1)[1].strip()
                break
        mhz = [line.split(":", 1)[1].strip() for line in text.splitlines() if line.startswith("cpu MHz")]
        if mhz:
            info["cpu_mhz"] = mhz[0]
        cache = [line.split(":", 1)[1].strip() for line in text.splitlines() if line.startswith("cache size")]
        if cache:
            info["cache"] = cache[0]
    except OSError:
        pass
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal"):
                    info["memory_gib"] = round(int(line.split()[1]) / 1024.0**2, 1)
    except OSError:
        pass
    try:
        out = subprocess.run(
            ["/usr/bin/python3", "-c", "import vtkmodules.vtkCommonCore as c; print(c.vtkVersion.GetVTKVersion())"],
            capture_output=True, text=True, timeout=60,
        )
        info["vtk_version"] = out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return info


def fmt_duration(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 60:d}m{seconds % 60:02d}s"


def run_one(spec, timeout):
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", json.dumps(spec)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"spec": spec, "error": f"timed out after {timeout} s"}
    lines = [l for l in proc.stdout.splitlines() if l.startswith("RESULT ")]
    if proc.returncode != 0 or not lines:
        tail = "\n".join((proc.stderr or "").strip().splitlines()[-15:])
        return {"spec": spec, "error": f"worker exit status {proc.returncode}", "stderr": tail}
    result = json.loads(lines[-1][len("RESULT "):])
    if proc.stderr.strip():
        result["stderr"] = "\n".join(proc.stderr.strip().splitlines()[-15:])
    return result


def stats(values):
    values = [v for v in values if v is not None]
    if not values:
        return None
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "n": len(values)}


def summarise(results, scenes, sizes, renderers):
    rows = []
    for scene in scenes:
        for size in sizes:
            group = {}
            for renderer in renderers:
                runs = [
                    r
                    for r in results
                    if r["spec"]["scene"] == scene["key"]
                    and r["spec"]["size"] == size
                    and r["spec"]["renderer"] == renderer
                ]
                ok = [r for r in runs if "error" not in r]
                if not runs:
                    continue
                row = {
                    "scene": scene["key"],
                    "size": size,
                    "renderer": renderer,
                    "runs": len(runs),
                    "failures": [r.get("error") for r in runs if "error" in r],
                }
                if ok:
                    cells = ok[0]["cells"]
                    row["cells"] = cells
                    row["first"] = stats([r["first"]["seconds"] for r in ok])
                    row["later"] = stats([r["later"]["seconds"] for r in ok])
                    row["first_cpu"] = stats([r["first"]["cpu_seconds"] for r in ok])
                    row["later_cpu"] = stats([r["later"]["cpu_seconds"] for r in ok])
                    row["peak_delta_bytes"] = stats([r["peak_delta_bytes"] for r in ok])
                    row["peak_delta_bytes_per_tet"] = row["peak_delta_bytes"]["median"] / cells
                    row["threads"] = ok[0].get("threads")
                    row["image_mean"] = statistics.median(r["image_mean"] for r in ok)
                    row["image_coverage"] = statistics.median(r["image_coverage"] for r in ok)
                    if renderer.startswith("meray"):
                        row["lost_rays"] = max(
                            max(r["first"]["lost_rays"], r["later"]["lost_rays"]) for r in ok
                        )
                        last = ok[-1]
                        row["meray_bytes"] = last["meray_bytes"]
                        row["aux_bytes_per_tet"] = last["meray_bytes"]["auxiliary"] / cells
                        row["aux_bytes_per_tet_range"] = [
                            min(r["meray_bytes"]["auxiliary"] for r in ok) / cells,
                            max(r["meray_bytes"]["auxiliary"] for r in ok) / cells,
                        ]
                        row["cached_faces"] = last.get("cached_faces")
                        row["mesh_statistics"] = last.get("mesh_statistics")
                        for which in ("first", "later"):
                            for part in ("preprocess", "setup", "ray", "render"):
                                row[f"{which}_mapper_{part}_seconds"] = statistics.median(
                                    r[which][f"mapper_{part}_seconds"] for r in ok
                                )
                    if renderer.startswith("vtk-bunyk"):
                        row["integrator"] = ok[0].get("integrator")
                group[renderer] = row
            ref = group.get(REFERENCE)
            for row in group.values():
                if ref and "first" in ref and "first" in row:
                    row["bunyk_over_this_first"] = ref["first"]["median"] / row["first"]["median"]
                    row["bunyk_over_this_later"] = ref["later"]["median"] / row["later"]["median"]
                rows.append(row)
    return rows


def fmt_time(s):
    if s is None:
        return "—"
    return f"{s['median']:.2f} ({s['min']:.2f}–{s['max']:.2f})"


def write_markdown(path, doc):
    m = doc["machine"]
    cfg = doc["config"]
    lines = []
    lines.append("# meray benchmarks")
    lines.append("")
    lines.append(
        f"Generated by `scripts/benchmark.py` on {doc['date']} "
        f"(total run time {fmt_duration(doc['total_seconds'])}). Regenerate with:"
    )
    lines.append("")
    lines.append("```")
    lines.append(doc["command"])
    lines.append("```")
    lines.append("")
    lines.append("## Machine")
    lines.append("")
    lines.append(f"- CPU: {m.get('cpu_model', '?')} ({m.get('cpu_mhz', '?')} MHz, cache {m.get('cache', '?')}), {m.get('cores')} cores")
    lines.append(f"- Memory: {m.get('memory_gib', '?')} GiB; kernel {m.get('kernel')}; VTK {m.get('vtk_version', '?')}")
    b = doc["build"]
    lines.append(
        f"- meray: commit {b.get('commit', '?')}"
        + (" with uncommitted changes" if b.get("tracked_changes") else "")
        + f", {b.get('build_type', '?')} build in `{b.get('build_dir')}` (source `{b.get('source_dir', '?')}`)"
    )
    lines.append(
        f"- Load average (1 min) at start / end: {doc['loadavg_start']:.2f} / {doc['loadavg_end']:.2f} "
        "(the machine is shared: other jobs ran concurrently, hence the min–max spreads)"
    )
    lines.append(
        f"- Threads: meray {cfg['threads']} (SetNumberOfThreads); VTK ray cast mapper "
        f"{cfg['threads']} (SetNumberOfThreads; its vtkMultiThreader default here is "
        f"{doc.get('vtk_default_threads', '?')}); ZSweep is single-threaded"
    )
    lines.append("")
    lines.append("## Setup")
    lines.append("")
    lines.append(
        f"- Scenes: " + "; ".join(f"{s['label']}" for s in cfg["scenes"]) + ". Image sizes: "
        + ", ".join(f"{s}²" for s in cfg["sizes"]) + f". Repeats: {cfg['repeats']} (renderer order rotated every repeat)."
    )
    lines.append(
        f"- Camera: perspective (view angle {VIEW_ANGLE:g}°), oblique (azimuth {CAMERA_AZIMUTH:g}°, "
        f"elevation {CAMERA_ELEVATION:g}°), reset to fit the bounds (`meray.fit_camera`). The later "
        f"frame is rendered after `Azimuth({LATER_AZIMUTH_STEP:g})` and a clipping-range reset."
    )
    lines.append(
        f"- Transfer function (same for all renderers): `meray.default_property` — 3-node colour ramp, "
        f"2-point opacity ramp 0 → {OPACITY_MAX:g} over the scalar range, ScalarOpacityUnitDistance = "
        f"{UNIT_DISTANCE_FRACTION:g} × bounding-box diagonal: dense, the whole mesh contributes "
        f"(largest pixel opacity in meray's images: {doc.get('max_alpha', float('nan')):.2f}, so "
        "early ray termination at 0.99 never triggers and every ray crosses the whole mesh)."
    )
    lines.append(
        "- **First frame**: a fresh process and a fresh mapper, so everything is included: for meray "
        "the topology build (face neighbours), view transform, entry lists and ray casting; for VTK "
        "Bunyk its triangle list, view-dependent data, integrator tables (the default "
        "vtkUnstructuredGridPreIntegration builds its pre-integration table here) and ray casting. "
        "**Later frame**: the next frame after the azimuth change (meray: no topology, ME updates "
        "its face cache; VTK Bunyk recomputes its per-face view data)."
    )
    lines.append(
        "- `meray-ME` / `meray-EME`: wall time of `RenderToImage()` into a preallocated float RGBA "
        "array, no window. `*-window` and all `vtk-*` rows: wall time of `vtkRenderWindow::Render()` "
        "+ `WaitForCompletion()` of an offscreen window of that size (Xvfb/Mesa) whose GL context was "
        "created by an earlier empty render; this includes the mapper's ray casting and the image "
        "upload and draw through VTK's ray-cast image display helper."
    )
    lines.append(
        "- **aux B/tet**: meray's own exact count, `GetAuxiliaryBytes()` / cells after the later "
        "frame (structures beyond the input grid; breakdown below). **peak ΔRSS**: measured in the "
        "worker process: RSS after loading the grid and creating the window/camera/output array "
        "(heap trimmed; for `meray-ME`/`-EME` this includes the touched output array) vs the peak RSS (VmHWM, reset via /proc/self/clear_refs at the baseline) after "
        "both frames; median over repeats. It includes everything the renderer allocates transiently "
        "(for meray the peak topology use-sets, for VTK the 8-bit image, GL texture, integrator tables)."
    )
    lines.append(
        "- **Bunyk÷row**: median time of `vtk-bunyk` divided by this row's median (> 1: this row is "
        "faster than VTK Bunyk). **CPU s**: median user + system seconds of the worker process "
        "during the frame, all threads together (less sensitive to other jobs on the machine than "
        "wall time; ideal 2-thread scaling gives CPU ≈ 2 × wall). **img mean**: mean 0–255 value of the later frame's pixels over black "
        "(sanity check that all renderers draw the same picture)."
    )
    lines.append("")
    lines.append("## Results")
    lines.append("")
    lines.append(
        "| scene | size | renderer | first frame s, median (min–max) | later frame s, median (min–max) "
        "| CPU s first / later | aux B/tet | peak ΔRSS MB | peak ΔRSS B/tet | lost rays | Bunyk÷row first "
        "| Bunyk÷row later | img mean |"
    )
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    labels = {s["key"]: s["short"] for s in cfg["scenes"]}
    for row in doc["summary"]:
        if "first" not in row:
            lines.append(
                f"| {labels[row['scene']]} | {row['size']}² | {row['renderer']} | failed: "
                f"{'; '.join(str(f) for f in row['failures'])} | | | | | | | | | |"
            )
            continue
        aux = f"{row['aux_bytes_per_tet']:.1f}" if "aux_bytes_per_tet" in row else "—"
        lost = str(row["lost_rays"]) if "lost_rays" in row else "—"
        r1 = f"{row['bunyk_over_this_first']:.2f}" if "bunyk_over_this_first" in row else "—"
        r2 = f"{row['bunyk_over_this_later']:.2f}" if "bunyk_over_this_later" in row else "—"
        name = row["renderer"]
        if row.get("failures"):
            name += f" ({len(row['failures'])} failed)"
        lines.append(
            f"| {labels[row['scene']]} | {row['size']}² | {name} | {fmt_time(row['first'])} | "
            f"{fmt_time(row['later'])} | {row['first_cpu']['median']:.2f} / {row['later_cpu']['median']:.2f} | {aux} | {row['peak_delta_bytes']['median'] / 1e6:.1f} | "
            f"{row['peak_delta_bytes_per_tet']:.1f} | {lost} | {r1} | {r2} | {row['image_mean']:.1f} |"
        )
    lines.append("")
    lines.append("### meray: auxiliary structures after the later frame (bytes per tet)")
    lines.append("")
    lines.append(
        "| scene | size | mode | neighbours + boundary list | view-space points | ME face cache "
        "| entry lists (peak) | copied arrays | **total** | peak while building topology | cached faces "
        "| first frame: preprocess / setup / rays s | later frame: setup / rays s |"
    )
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for row in doc["summary"]:
        if row["renderer"] not in ("meray-ME", "meray-EME") or "meray_bytes" not in row:
            continue
        b = row["meray_bytes"]
        c = row["cells"]
        faces = row.get("mesh_statistics", {}).get("faces")
        cached = f"{row['cached_faces']:,}" + (f" of {faces:,}" if faces else "")
        lines.append(
            f"| {labels[row['scene']]} | {row['size']}² | {row['renderer'][6:]} | "
            f"{b['neighbors'] / c:.1f} | {b['view_points'] / c:.1f} | {b['face_cache'] / c:.1f} | "
            f"{b['entry_lists'] / c:.1f} | {b['copied_arrays'] / c:.1f} | **{b['auxiliary'] / c:.1f}** | "
            f"{b['peak_topology'] / c:.1f} | {cached} | "
            f"{row['first_mapper_preprocess_seconds']:.2f} / {row['first_mapper_setup_seconds']:.2f} / "
            f"{row['first_mapper_ray_seconds']:.2f} | "
            f"{row['later_mapper_setup_seconds']:.2f} / {row['later_mapper_ray_seconds']:.2f} |"
        )
    lines.append("")
    lines.append(
        "CPU seconds (user + system, all threads) of every frame, the mapper's own timings, RSS "
        "values, image statistics and the load average at each measurement are in `benchmarks.json`."
    )
    if doc.get("notes"):
        lines.append("")
        lines.append("## Notes")
        lines.append("")
        for note in doc["notes"]:
            lines.append(f"- {note}")
    if doc.get("plot"):
        lines.append("")
        lines.append(f"![benchmark times]({doc['plot']})")
    lines.append("")
    with open(path, "w") as f:
        f.write("\n".join(lines))


def write_plot(path, doc):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    summary = [r for r in doc["summary"] if "first" in r]
    groups = []
    for r in summary:
        key = (r["scene"], r["size"])
        if key not in groups:
            groups.append(key)
    renderers = [x for x in ALL_RENDERERS if any(r["renderer"] == x for r in summary)]
    labels = {s["key"]: s["short"] for s in doc["config"]["scenes"]}
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8), sharey=True)
    width = 0.8 / max(1, len(renderers))
    for ax, which in zip(axes, ("first", "later")):
        for k, renderer in enumerate(renderers):
            xs, ys, lo, hi = [], [], [], []
            for g, (scene, size) in enumerate(groups):
                for r in summary:
                    if r["scene"] == scene and r["size"] == size and r["renderer"] == renderer:
                        s = r[which]
                        xs.append(g + (k - (len(renderers) - 1) / 2) * width)
                        ys.append(s["median"])
                        lo.append(s["median"] - s["min"])
                        hi.append(s["max"] - s["median"])
            ax.bar(xs, ys, width, yerr=[lo, hi], capsize=2, label=renderer)
        ax.set_xticks(range(len(groups)))
        ax.set_xticklabels([f"{labels[s]}\n{z}²" for s, z in groups])
        ax.set_yscale("log")
        ax.set_title(f"{which} frame (median, min–max)")
        ax.grid(axis="y", which="both", alpha=0.3)
    axes[0].set_ylabel("seconds")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument(
        "--from-json", metavar="JSON",
        help="rewrite benchmarks.md/.png (in --output-dir, default the JSON's folder) from a "
        "previous run's benchmarks.json without measuring",
    )
    parser.add_argument("--quick", action="store_true", help="smoke test: n=12, 64x64, 1 repeat, no files in docs/")
    parser.add_argument("--repeats", type=int, default=None, help="repeats per measurement (default 5; quick: 1)")
    parser.add_argument("--n", type=int, default=None, help="vtkRTAnalyticSource cells per axis (default 60; quick: 12)")
    parser.add_argument("--sizes", type=int, nargs="+", default=None, help="image sizes (default 512 1024; quick: 64)")
    parser.add_argument("--scenes", nargs="+", choices=["rt", "combustion"], default=["rt", "combustion"])
    parser.add_argument("--renderers", nargs="+", choices=ALL_RENDERERS, default=ALL_RENDERERS)
    parser.add_argument("--threads", type=int, default=2, help="threads for meray and VTK's ray cast mapper")
    parser.add_argument("--zsweep-max-size", type=int, default=512, help="ZSweep only at sizes up to this")
    parser.add_argument(
        "--zsweep-limit", type=float, default=150.0,
        help="skip further ZSweep repeats of a scene/size once one measurement took longer (s)",
    )
    parser.add_argument("--timeout", type=float, default=1200.0, help="per-worker timeout (s)")
    parser.add_argument(
        "--build-dir", default=None,
        help="meray build tree to measure (default $MERAY_BUILD_DIR or build/)",
    )
    parser.add_argument(
        "--note", action="append", default=[],
        help="free-form note for the report's Notes section (repeatable; also with --from-json)",
    )
    parser.add_argument("--output-dir", default=None, help="default docs/ (quick: build/benchmark-quick/)")
    args = parser.parse_args()

    if args.worker:
        result = run_worker(json.loads(args.worker))
        print("RESULT " + json.dumps(result), flush=True)
        return 0

    if args.from_json:
        with open(args.from_json) as f:
            doc = json.load(f)
        out_dir = args.output_dir or os.path.dirname(os.path.abspath(args.from_json))
        os.makedirs(out_dir, exist_ok=True)
        scenes = doc["config"]["scenes"]
        doc["summary"] = summarise(doc["runs"], scenes, doc["config"]["sizes"], doc["config"]["renderers"])
        doc.pop("plot", None)
        doc["notes"] = doc.get("notes", []) + args.note
        if write_plot(os.path.join(out_dir, "benchmarks.png"), doc):
            doc["plot"] = "benchmarks.png"
        if os.path.abspath(os.path.join(out_dir, "benchmarks.json")) != os.path.abspath(args.from_json):
            with open(os.path.join(out_dir, "benchmarks.json"), "w") as f:
                json.dump(doc, f, indent=1)
        write_markdown(os.path.join(out_dir, "benchmarks.md"), doc)
        print(f"benchmark: rewrote {out_dir}/benchmarks.md from {args.from_json}")
        return 0

    needs_display = any(r.endswith("-window") or r.startswith("vtk-") for r in args.renderers)
    if needs_display and not os.environ.get("DISPLAY") and not os.environ.get("MERAY_BENCH_XVFB"):
        os.environ["MERAY_BENCH_XVFB"] = "1"
        cmd = ["xvfb-run", "-a", sys.executable, os.path.abspath(__file__)] + sys.argv[1:]
        return subprocess.call(cmd)

    quick = args.quick
    build_dir = os.path.abspath(args.build_dir) if args.build_dir else default_build_dir()
    os.environ["MERAY_BENCH_BUILD"] = build_dir  # inherited by the workers
    repeats = args.repeats or (1 if quick else 5)
    n = args.n or (12 if quick else 60)
    sizes = args.sizes or ([64] if quick else [512, 1024])
    out_dir = args.output_dir or (
        os.path.join(ROOT, "build", "benchmark-quick") if quick else os.path.join(ROOT, "docs")
    )
    os.makedirs(out_dir, exist_ok=True)

    scene_defs = {
        "rt": {"key": "rt", "short": f"RTAnalytic n={n}", "label": f"tetrahedralised vtkRTAnalyticSource, n={n} ({5 * n ** 3:,} tets)"},
        "combustion": {"key": "combustion", "short": "combustion", "label": "combustion chamber, Density (215,040 tets)"},
    }
    scenes = [scene_defs[s] for s in args.scenes]
    renderers = list(args.renderers)

    plan = []
    for rep in range(repeats):
        order = renderers[rep % len(renderers):] + renderers[: rep % len(renderers)]
        for scene in scenes:
            for size in sizes:
                for renderer in order:
                    if renderer == "vtk-zsweep" and size > args.zsweep_max_size:
                        continue
                    plan.append((rep, scene, size, renderer))

    command = "xvfb-run -a /usr/bin/python3 scripts/benchmark.py" + (
        " " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else ""
    )
    print(f"benchmark: {len(plan)} measurements, {repeats} repeat(s), output in {out_dir}", flush=True)
    machine = machine_description()
    build = build_description(build_dir)
    start = time.perf_counter()
    load_start = os.getloadavg()[0]
    results = []
    notes = list(args.note)
    skipped = set()
    for i, (rep, scene, size, renderer) in enumerate(plan):
        key = (scene["key"], size, renderer)
        tag = f"rep {rep + 1}/{repeats} {scene['short']} {size}² {renderer}"
        if key in skipped:
            print(f"[{i + 1:3d}/{len(plan)} {fmt_duration(time.perf_counter() - start)}] {tag}: skipped", flush=True)
            continue
        spec = {"scene": scene["key"], "n": n, "size": size, "renderer": renderer, "threads": args.threads, "repeat": rep}
        result = run_one(spec, args.timeout)
        results.append(result)
        elapsed = fmt_duration(time.perf_counter() - start)
        if "error" in result:
            print(f"[{i + 1:3d}/{len(plan)} {elapsed}] {tag}: FAILED: {result['error']}", flush=True)
            if result.get("stderr"):
                print("    " + result["stderr"].replace("\n", "\n    "), flush=True)
            continue
        extra = ""
        if renderer.startswith("meray"):
            lost = max(result["first"]["lost_rays"], result["later"]["lost_rays"])
            extra = f", aux {result['meray_bytes']['auxiliary'] / result['cells']:.1f} B/tet, lost rays {lost}"
            if lost:
                extra += " (!)"
        print(
            f"[{i + 1:3d}/{len(plan)} {elapsed}] {tag}: first {result['first']['seconds']:.2f} s, "
            f"later {result['later']['seconds']:.2f} s, peak ΔRSS {result['peak_delta_bytes'] / 1e6:.0f} MB"
            f"{extra}, load {result['later']['loadavg']:.1f} (worker {result['worker_seconds']:.1f} s)",
            flush=True,
        )
        if renderer == "vtk-zsweep" and result["worker_seconds"] > args.zsweep_limit:
            skipped.add(key)
            notes.append(
                f"ZSweep at {scene['short']} {size}² took {result['worker_seconds']:.0f} s in one "
                f"measurement (> {args.zsweep_limit:g} s): its remaining repeats were skipped."
            )

    vtk_default_threads = next(
        (r.get("vtk_default_threads") for r in results if "vtk_default_threads" in r), None
    )
    doc = {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "command": command,
        "machine": machine,
        "build": build,
        "loadavg_start": load_start,
        "loadavg_end": os.getloadavg()[0],
        "vtk_default_threads": vtk_default_threads,
        "config": {
            "quick": quick,
            "repeats": repeats,
            "n": n,
            "sizes": sizes,
            "scenes": scenes,
            "renderers": renderers,
            "threads": args.threads,
            "camera": {
                "azimuth": CAMERA_AZIMUTH,
                "elevation": CAMERA_ELEVATION,
                "view_angle": VIEW_ANGLE,
                "later_azimuth_step": LATER_AZIMUTH_STEP,
            },
            "transfer_function": {
                "opacity_ramp": [0.0, OPACITY_MAX],
                "unit_distance_fraction_of_diagonal": UNIT_DISTANCE_FRACTION,
            },
            "zsweep_max_size": args.zsweep_max_size,
        },
        "notes": notes,
        "total_seconds": time.perf_counter() - start,
    }
    doc["summary"] = summarise(results, scenes, sizes, renderers)
    alphas = [r["image_max_alpha"] for r in results if "image_max_alpha" in r]
    doc["max_alpha"] = max(alphas) if alphas else float("nan")
    doc["runs"] = results
    plot_path = os.path.join(out_dir, "benchmarks.png")
    if write_plot(plot_path, doc):
        doc["plot"] = "benchmarks.png"
    with open(os.path.join(out_dir, "benchmarks.json"), "w") as f:
        json.dump(doc, f, indent=1)
    write_markdown(os.path.join(out_dir, "benchmarks.md"), doc)
    failures = [r for r in results if "error" in r]
    lost = [
        r for r in results
        if "error" not in r and r["spec"]["renderer"].startswith("meray")
        and max(r["first"]["lost_rays"], r["later"]["lost_rays"]) > 0
    ]
    print(
        f"benchmark: done in {fmt_duration(doc['total_seconds'])}: {len(results)} measurements, "
        f"{len(failures)} failed, {len(lost)} with lost rays; wrote {out_dir}/benchmarks.md, .json"
        + (", .png" if doc.get("plot") else ""),
        flush=True,
    )
    return 1 if failures or lost else 0


if __name__ == "__main__":
    sys.exit(main())
