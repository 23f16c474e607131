"""meray bench: run time against error of meray's integrators and VTK's unstructured-grid mappers.

One invocation renders every scene, transfer function and image size with

  meray-{ME,EME}-{linear,thesis,preint,homogeneous,reference}
                          vtkMERayVolumeMapper::RenderToImage (no window), --threads threads,
                          each traversal mode with each integrator (preint: partial
                          pre-integration, table --preint-size^2)
  vtk-bunyk               vtkUnstructuredGridVolumeRayCastMapper (Bunyk), its default integrator
                          (vtkUnstructuredGridPreIntegration for point scalars, homogeneous for
                          cell scalars), AutoAdjustSampleDistances off, ISD 1, --threads threads
  vtk-bunyk-linear        the same with vtkUnstructuredGridLinearRayIntegrator
  vtk-bunyk-partial       ... vtkUnstructuredGridPartialPreIntegration
  vtk-bunyk-homogeneous   ... vtkUnstructuredGridHomogeneousRayIntegrator
  vtk-zsweep              vtkUnstructuredGridVolumeZSweepMapper (single-threaded), sizes up to
                          --zsweep-max-size only

Every measurement runs in a fresh worker process: it loads the scene, records its RSS, resets the
peak-RSS counter, creates the mapper, times the first frame (preprocessing included) and a later
frame (camera azimuth +2 degrees), reads the peak RSS, and saves the later frame's image. Repeats
rotate the renderer order. Each image is compared with the reference image of the same scene,
transfer function, size and camera: meray-EME-reference (split at the transfer-function nodes,
adaptive quadrature, ~1e-13 per piece). Errors are in 1/255 units of the image over black.

Writes <output-dir>/benchmarks.json, benchmarks.md and (with matplotlib) benchmarks.png.

    bin/meray bench                       # the full run, writes docs/ (see --help for the plan)
    bin/meray bench --quick               # smoke test: 320 tets, 32^2, 1 repeat
    bin/meray bench --from-json docs/benchmarks.json   # rewrite the report without measuring

Without a DISPLAY the command re-runs itself under `xvfb-run -a` (VTK's mappers need a window).
"""

import argparse
import datetime
import json
import math
import os
import shlex
import shutil
import sys
import tempfile
import time

from meray import benchtools
from meray.options import INTEGRATORS, MODES, VECTOR_LANES, WALKS, Parser, set_walk
from meray.progress import Progress

MERAY_RENDERERS = [f"meray-{m}-{i}" for m in MODES for i in INTEGRATORS]
# Empty-space skipping off (SetSkipEmptyCells(0)): the "before" of that optimisation.
MERAY_RENDERERS += [f"meray-{m}-preint-noskip" for m in MODES]
VTK_BUNYK = {
    "vtk-bunyk": None,
    "vtk-bunyk-linear": "vtkUnstructuredGridLinearRayIntegrator",
    "vtk-bunyk-partial": "vtkUnstructuredGridPartialPreIntegration",
    "vtk-bunyk-homogeneous": "vtkUnstructuredGridHomogeneousRayIntegrator",
}
VTK_RENDERERS = list(VTK_BUNYK) + ["vtk-zsweep"]
ALL_RENDERERS = MERAY_RENDERERS + VTK_RENDERERS
REFERENCE = "meray-EME-reference"
SCENES = ["rt", "combustion", "limb", "holes"]
FUNCTIONS = ["dense", "sparse", "sparse10"]

CAMERA_AZIMUTH = 30.0  # oblique view: azimuth and elevation applied to a +z view, then refit
CAMERA_ELEVATION = 20.0
VIEW_ANGLE = 30.0  # perspective
LATER_AZIMUTH_STEP = 2.0  # degrees between the first and the later frame
# Dense: opacity ramp 0 -> 1 over the scalar range, unit distance 0.25 x bounding-box diagonal.
DENSE_UNIT_FRACTION = 0.25
# Sparse: three narrow opacity tents (centre, half-width as fractions of the range, peak).
SPARSE_TENTS = [(0.3, 0.03, 1.0), (0.55, 0.02, 0.8), (0.8, 0.03, 1.0)]
SPARSE_UNIT_FRACTION = 0.02
# Sparse10: one opacity tent placed (from the mesh's own cell scalar ranges) so that this
# fraction of the cells has a non-zero opacity somewhere: the rest is empty space.
SPARSE10_VISIBLE = 0.10
RAY_OFFSET = 0.0  # meray's rays through pixel corners, as VTK's
MAXIMUM_OPACITY = 1.0  # meray: no early ray termination (VTK's Bunyk stops at 0.99, hard-coded)
PATH_TOLERANCE = 1e-4  # defective pixel: path length off the reference by > this x diagonal
COVER_THRESHOLD = 2.0  # ... or coverage differs where the brighter image is >= this (1/255)


# --------------------------------------------------------------------------------------------
# Worker: one (scene, function, size, renderer) measurement in its own process.
# --------------------------------------------------------------------------------------------



def load_scene(meray, spec):
    scene = spec["scene"]
    if scene == "rt":
        return meray.data.rt_analytic(spec["n"])
    if scene == "combustion":
        return meray.data.combustion_chamber()
    if scene == "limb":
        return meray.data.limb()
    if scene == "holes":
        return meray.data.tetgen_holes(spec["holes_max_volume"], cache_dir=spec.get("cache_dir"))
    raise ValueError(f"unknown scene {scene}")


def scene_scalars(grid):
    """(array, 'point' | 'cell') of the grid's active scalars."""
    array = grid.GetPointData().GetScalars()
    if array is not None:
        return array, "point"
    return grid.GetCellData().GetScalars(), "cell"


def scene_property(meray, grid, function):
    b = grid.GetBounds()
    diag = math.hypot(*(b[2 * i + 1] - b[2 * i] for i in range(3)))
    array, _ = scene_scalars(grid)
    lo, hi = array.GetRange()
    if function == "dense":
        return meray.default_property((lo, hi), opacity=1.0, unit_distance=DENSE_UNIT_FRACTION * diag), diag
    span = hi - lo
    colors = [(lo, (0.1, 0.2, 0.9)), (lo + 0.5 * span, (0.9, 0.9, 0.9)), (hi, (0.9, 0.4, 0.1))]
    opacity = [(lo, 0.0)]
    for centre, half, peak in SPARSE_TENTS:
        opacity += [(lo + (centre - half) * span, 0.0), (lo + centre * span, peak), (lo + (centre + half) * span, 0.0)]
    if function == "sparse10":
        centre, half = sparse10_tent(grid)
        opacity = [(lo, 0.0), (centre - half, 0.0), (centre, 1.0), (centre + half, 0.0), (hi, 0.0)]
        return meray.transfer_property(colors, opacity, SPARSE_UNIT_FRACTION * diag), diag
    opacity.append((hi, 0.0))
    return meray.transfer_property(colors, opacity, SPARSE_UNIT_FRACTION * diag), diag


def cell_scalar_ranges(grid):
    """Per-cell (min, max) of the active scalars (point scalars over each cell's points)."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy

    array, where = scene_scalars(grid)
    values = vtk_to_numpy(array).astype(np.float64).reshape(-1)
    if where == "cell":
        return values, values
    cells = grid.GetCells()
    conn = vtk_to_numpy(cells.GetConnectivityArray())
    offsets = vtk_to_numpy(cells.GetOffsetsArray())[:-1]
    point_values = values[conn]
    return np.minimum.reduceat(point_values, offsets), np.maximum.reduceat(point_values, offsets)


def sparse10_tent(grid, fraction=SPARSE10_VISIBLE):
    """(centre, half-width) of an opacity tent that SPARSE10_VISIBLE of the cells meet.

    A cell meets the tent when its scalar range overlaps the open interval (centre - half,
    centre + half): the cells meray's empty-space skipping keeps. The centre is the quantile
    of the cells' mid values whose level set the fewest cells straddle, the half-width found
    by bisection (0 when that level set alone holds more than `fraction` of the cells)."""
    import numpy as np

    lo, hi = cell_scalar_ranges(grid)
    s_lo, s_hi = float(lo.min()), float(hi.max())

    def visible(centre, half):
        return float(np.mean((hi > centre - half) & (lo < centre + half)))

    # The centre: among quantiles of the cells' mid values, the one whose level set the fewest
    # cells straddle (the tent then covers cells spread over the mesh, not one region).
    mids = 0.5 * (lo + hi)
    candidates = [float(np.quantile(mids, q)) for q in np.linspace(0.05, 0.95, 37)]
    centre = min(candidates, key=lambda c: visible(c, 0.0))
    a, b = 0.0, s_hi - s_lo
    for _ in range(60):
        m = 0.5 * (a + b)
        if visible(centre, m) < fraction:
            a = m
        else:
            b = m
    return centre, b


def worker(spec):
    t_start = time.perf_counter()
    out = {"spec": spec}
    import meray

    out["meray_module"] = os.path.abspath(meray.merayFilters.__file__)
    import gc

    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkFloatArray
    from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow, vtkVolume
    import vtkmodules.vtkRenderingVolume as rv

    renderer = spec["renderer"]
    size = spec["size"]
    is_meray = renderer.startswith("meray")
    windowed = not is_meray

    t = time.perf_counter()
    grid = load_scene(meray, spec)
    out["load_seconds"] = time.perf_counter() - t
    out["cells"] = grid.GetNumberOfCells()
    out["points"] = grid.GetNumberOfPoints()
    out["scalars"] = scene_scalars(grid)[1]
    bounds = grid.GetBounds()
    prop, diag = scene_property(meray, grid, spec["function"])
    out["diagonal"] = diag

    camera = meray.fit_camera(bounds, azimuth=CAMERA_AZIMUTH, elevation=CAMERA_ELEVATION, view_angle=VIEW_ANGLE)
    if windowed:
        window = vtkRenderWindow()
        display = meray.render.open_x_display() if window.IsA("vtkXOpenGLRenderWindow") else None
        if display is not None:
            window.SetDisplayId(display)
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
        rgba.SetNumberOfTuples(size * size)  # the output images, allocated before the baseline
        rgba.Fill(0.0)  # and touched, so that their pages are resident in the baseline RSS
        lengths = vtkFloatArray()
        lengths.SetNumberOfTuples(size * size)
        lengths.Fill(0.0)

    gc.collect()
    benchtools.trim_heap()
    out["rss_baseline"] = benchtools.memory_status()["VmRSS"]
    out["peak_reset"] = benchtools.reset_peak_rss()

    if is_meray:
        _, mode, integrator = renderer.split("-")[:3]
        mapper = meray.vtkMERayVolumeMapper()
        mapper.SetSkipEmptyCells(0 if renderer.endswith("-noskip") else 1)
        mapper.CountMissingRaysOn()
        mapper.SetMode(MODES[mode])
        mapper.SetIntegrator(INTEGRATORS[integrator])
        mapper.SetPreIntegrationTableSize(spec["preint_size"])
        mapper.SetNumberOfThreads(spec["threads"])
        set_walk(mapper, spec.get("walk", "auto"))
        # Rays through pixel corners as VTK's, so that images compare pixel by pixel, and no
        # early ray termination, so that the Reference is the exact integral.
        mapper.SetRayOffset(RAY_OFFSET)
        mapper.SetMaximumOpacity(MAXIMUM_OPACITY)
        out["threads"] = spec["threads"]
        out["integrator"] = mapper.GetIntegratorAsString()
    elif renderer in VTK_BUNYK:
        mapper = rv.vtkUnstructuredGridVolumeRayCastMapper()
        mapper.SetAutoAdjustSampleDistances(0)
        mapper.SetImageSampleDistance(1.0)
        out["vtk_default_threads"] = mapper.GetNumberOfThreads()
        mapper.SetNumberOfThreads(spec["threads"])
        out["threads"] = mapper.GetNumberOfThreads()
        if VTK_BUNYK[renderer]:
            mapper.SetRayIntegrator(getattr(rv, VTK_BUNYK[renderer])())
    elif renderer == "vtk-zsweep":
        mapper = rv.vtkUnstructuredGridVolumeZSweepMapper()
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
        c0, t0 = benchtools.cpu_seconds(), time.perf_counter()
        if windowed:
            window.Render()
            window.WaitForCompletion()
            ok = True
        else:
            # No path lengths in timed frames: asked for, they make meray walk every cell.
            ok = mapper.RenderToImage(volume, camera, size, size, rgba)
        wall, cpu = time.perf_counter() - t0, benchtools.cpu_seconds() - c0
        rec = {"seconds": wall, "cpu_seconds": cpu, "loadavg": os.getloadavg()[0]}
        if is_meray:
            if not ok:
                raise RuntimeError("RenderToImage failed: " + mapper.GetLastErrorMessage())
            stats = meray.frame_statistics(mapper)
            seconds = stats.pop("seconds")
            stats.pop("bytes")  # what the mapper holds is recorded once, after the frames
            # The record's counts at the top level and its times under the names the reports
            # (and their JSON, which --from-json re-reads) have always used.
            rec.update(stats, mapper_preprocess_seconds=seconds["preprocess"],
                       mapper_ray_seconds=seconds["rays"], mapper_phase_seconds=seconds)
        return rec

    first = frame()
    camera.Azimuth(LATER_AZIMUTH_STEP)
    camera.OrthogonalizeViewUp()
    ren.ResetCameraClippingRange(bounds)
    later = frame()
    status = benchtools.memory_status()
    out["peak_delta_bytes"] = status["VmHWM"] - out["rss_baseline"]
    out["first"] = first
    out["later"] = later
    if is_meray:
        out["meray_bytes"] = meray.frame_statistics(mapper)["bytes"]
    elif renderer in VTK_BUNYK:
        integrator = mapper.GetRayIntegrator()
        out["integrator"] = integrator.GetClassName() if integrator else "default (chosen inside Render)"

    # The later frame's image over black, 0..1, rows bottom first (as both VTK paths return it).
    if windowed:
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

        grab = vtkWindowToImageFilter()
        grab.SetInput(window)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.Update()
        rgb = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars()).astype(np.float32) / 255.0
        path = None
    else:
        img = vtk_to_numpy(rgba).reshape(-1, 4)
        rgb = np.clip(img[:, :3], 0.0, 1.0).astype(np.float32).copy()
        # The path lengths of the later view, for the defect count: one more (untimed) frame.
        if not mapper.RenderToImage(volume, camera, size, size, rgba, lengths):
            raise RuntimeError("RenderToImage failed: " + mapper.GetLastErrorMessage())
        out["path_frame_lost_rays"] = mapper.GetLastLostRayCount()
        out["path_frame_missing_rays"] = mapper.GetLastMissingRayCount()
        path = vtk_to_numpy(lengths).astype(np.float32).copy()
    if spec.get("image_out"):
        np.savez(spec["image_out"], rgb=rgb.reshape(-1, 3), path=path if path is not None else np.zeros(0))
    out["worker_seconds"] = time.perf_counter() - t_start
    return out


def image_metrics(rgb, path, ref_rgb, ref_path, diag, quantised):
    """Errors of one image against the reference image (1/255 units), covered and defective
    pixels. A pixel is covered when its ray meets the mesh (meray: path length > 0; VTK, which
    reports no path lengths: a non-zero pixel). Defective: meray, the path length differs from
    the reference's by more than PATH_TOLERANCE x diagonal; VTK, the coverage differs where the
    brighter of the two pixels is at least COVER_THRESHOLD / 255."""
    import numpy as np

    ref_cov = ref_path > 0
    value = rgb.max(axis=1) * 255.0
    ref_value = ref_rgb.max(axis=1) * 255.0
    if path is not None and path.size:
        covered = path > 0
        defective = (covered != ref_cov) | (np.abs(path - ref_path) > PATH_TOLERANCE * diag)
    else:
        covered = value > 0.25
        bright = np.maximum(value, ref_value) >= COVER_THRESHOLD
        defective = (covered != ref_cov) & bright
    union = covered | ref_cov
    diff = np.abs(rgb.astype(np.float64) - ref_rgb.astype(np.float64)) * 255.0
    pixel = diff.max(axis=1)[union] if union.any() else np.zeros(1)
    channels = diff[union] if union.any() else np.zeros((1, 3))
    return {
        "covered_pixels": int(covered.sum()),
        "reference_covered_pixels": int(ref_cov.sum()),
        "defective_pixels": int(defective.sum()),
        "rmse": float(math.sqrt(float((channels**2).mean()))),
        "max_error": float(pixel.max()),
        "p99_error": float(np.percentile(pixel, 99.0)),
        "quantised": quantised,
        "image_mean": float(rgb.mean() * 255.0),
    }


# --------------------------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------------------------


def run_one(spec, timeout, env):
    run = benchtools.run_worker([sys.executable, "-m", "meray.bench", "--worker", json.dumps(spec)],
                                env=env, timeout=timeout)
    if run.timed_out:
        return {"spec": spec, "error": f"timed out after {timeout:g} s"}
    result = benchtools.last_result(run.stdout)
    if run.returncode != 0 or result is None:
        return {"spec": spec, "error": f"worker exit status {run.returncode}",
                "stderr": benchtools.tail(run.stderr)}
    if run.stderr.strip():
        result["stderr"] = benchtools.tail(run.stderr)
    return result


def group_key(spec):
    return (spec["scene"], spec["function"], spec["size"])


def summarise(results, groups, renderers):
    rows = []
    for scene, function, size in groups:
        for renderer in renderers:
            runs = [r for r in results if group_key(r["spec"]) == (scene, function, size) and r["spec"]["renderer"] == renderer]
            if not runs:
                continue
            ok = [r for r in runs if "error" not in r]
            row = {
                "scene": scene, "function": function, "size": size, "renderer": renderer,
                "runs": len(runs), "failures": [r.get("error") for r in runs if "error" in r],
            }
            if ok:
                cells = ok[0]["cells"]
                row.update(
                    cells=cells,
                    scalars=ok[0].get("scalars"),
                    threads=ok[0].get("threads"),
                    integrator=ok[0].get("integrator"),
                    first=benchtools.stats([r["first"]["seconds"] for r in ok]),
                    later=benchtools.stats([r["later"]["seconds"] for r in ok]),
                    first_cpu=benchtools.stats([r["first"]["cpu_seconds"] for r in ok]),
                    later_cpu=benchtools.stats([r["later"]["cpu_seconds"] for r in ok]),
                    peak_delta_bytes=benchtools.stats([r["peak_delta_bytes"] for r in ok]),
                )
                if renderer.startswith("meray"):
                    row["aux_bytes"] = ok[-1]["meray_bytes"]["auxiliary"]
                    row["aux_bytes_per_tet"] = row["aux_bytes"] / cells
                    row["meray_bytes"] = ok[-1]["meray_bytes"]
                    row["lost_rays"] = max(max(r["first"]["lost_rays"], r["later"]["lost_rays"]) for r in ok)
                    row["missing_rays"] = max(benchtools.missing_rays(r) for r in ok)
                    visible = ok[-1]["later"].get("visible_cells", -1)
                    row["visible_cells"] = cells if visible is None or visible < 0 else visible
                measured = [r["metrics"] for r in ok if "metrics" in r]
                if measured:
                    row["metrics"] = {
                        "covered_pixels": measured[0]["covered_pixels"],
                        "reference_covered_pixels": measured[0]["reference_covered_pixels"],
                        "defective_pixels": max(m["defective_pixels"] for m in measured),
                        "rmse": benchtools.median(m["rmse"] for m in measured),
                        "p99_error": benchtools.median(m["p99_error"] for m in measured),
                        "max_error": max(m["max_error"] for m in measured),
                        "quantised": measured[0]["quantised"],
                    }
            rows.append(row)
    return rows


def integrator_choice(summary):
    """Per meray integrator (EME): the worst errors over all groups and the later-frame time
    summed over the groups where every integrator was measured, relative to Linear."""
    eme = [r for r in summary if r["renderer"].startswith("meray-EME-") and "later" in r
           and not r["renderer"].endswith("-noskip")]
    groups = {}
    for r in eme:
        groups.setdefault((r["scene"], r["function"], r["size"]), {})[r["renderer"]] = r
    names = sorted({r["renderer"] for r in eme}, key=lambda n: list(INTEGRATORS).index(n.split("-")[2]))
    complete = [g for g in groups.values() if all(n in g for n in names)]
    out = []
    for name in names:
        rows = [g[name] for g in groups.values() if name in g]
        errors = [r["metrics"]["max_error"] for r in rows if "metrics" in r]
        total = sum(g[name]["later"]["median"] for g in complete)
        cpu = sum(g[name]["later_cpu"]["median"] for g in complete)
        has_linear = "meray-EME-linear" in names
        linear = sum(g["meray-EME-linear"]["later"]["median"] for g in complete) if has_linear else None
        linear_cpu = sum(g["meray-EME-linear"]["later_cpu"]["median"] for g in complete) if has_linear else None
        worst = max(errors) if errors else None
        worst_group = None
        if errors:
            worst_row = max((r for r in rows if "metrics" in r), key=lambda r: r["metrics"]["max_error"])
            worst_group = f"{worst_row['scene']} {worst_row['function']} {worst_row['size']}²"
        out.append({
            "renderer": name,
            "worst_max_error": worst,
            "worst_group": worst_group,
            "worst_rmse": max((r["metrics"]["rmse"] for r in rows if "metrics" in r), default=None),
            "later_seconds_total": total,
            "relative_to_linear": total / linear if linear else None,
            "later_cpu_seconds_total": cpu,
            "cpu_relative_to_linear": cpu / linear_cpu if linear_cpu else None,
            "qualifies": worst is not None and worst <= 1.0,
            "groups": len(rows),
        })
    qualifying = [c for c in out if c["qualifies"] and not c["renderer"].endswith("reference")]
    fastest = min(qualifying, key=lambda c: c["later_seconds_total"]) if qualifying else None
    return {"integrators": out, "fastest_qualifying": fastest["renderer"] if fastest else None,
            "complete_groups": len(complete)}


def fmt_time(s):
    if s is None:
        return "—"
    return f"{s['median']:.2f} ({s['min']:.2f}–{s['max']:.2f})"


def fmt_err(v):
    if v is None:
        return "—"
    return "0" if v == 0 else (f"{v:.2g}" if v < 0.01 else f"{v:.3f}" if v < 10 else f"{v:.1f}")


SCENE_LABELS = {
    "rt": "tetrahedralised vtkRTAnalyticSource",
    "combustion": "combustion chamber (Density, point scalars)",
    "limb": "limb (chem_0, cell scalars)",
    "holes": "TetGen box with two cavities (point scalar x + y z)",
}


def scene_short(doc, key):
    for s in doc["config"]["scenes"]:
        if s["key"] == key:
            return s["short"]
    return key


def results_table(doc, rows):
    lines = [
        "| scene | TF | size | renderer | first frame s, median (min–max) | later frame s, median (min–max) "
        "| CPU s first / later | aux B/tet | peak ΔRSS MB | covered px | defective px | RMSE | p99 | max |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        name = row["renderer"] + (f" ({len(row['failures'])} failed)" if row.get("failures") else "")
        if "first" not in row:
            lines.append(f"| {scene_short(doc, row['scene'])} | {row['function']} | {row['size']}² | {name} | failed: "
                         f"{'; '.join(str(f) for f in row['failures'])} | | | | | | | | | |")
            continue
        m = row.get("metrics", {})
        aux = f"{row['aux_bytes_per_tet']:.1f}" if "aux_bytes_per_tet" in row else "—"
        q = "†" if m.get("quantised") else ""
        lines.append(
            f"| {scene_short(doc, row['scene'])} | {row['function']} | {row['size']}² | {name} | {fmt_time(row['first'])} | "
            f"{fmt_time(row['later'])} | {row['first_cpu']['median']:.2f} / {row['later_cpu']['median']:.2f} | {aux} | {row['peak_delta_bytes']['median'] / 1e6:.1f} | "
            f"{m.get('covered_pixels', '—')} | {m.get('defective_pixels', '—')} | {fmt_err(m.get('rmse'))}{q} | "
            f"{fmt_err(m.get('p99_error'))}{q} | {fmt_err(m.get('max_error'))}{q} |"
        )
    return lines


def write_markdown(path, doc):
    m = doc["machine"]
    cfg = doc["config"]
    b = doc["build"]
    lines = ["# meray benchmarks: run time against error", ""]
    lines.append(f"Generated by `meray bench` on {doc['date']} (total run time {benchtools.fmt_duration(doc['total_seconds'])}). Regenerate with:")
    lines += ["", "```", doc["command"], "```", ""]
    lines += ["## Machine", ""]
    lines.append(f"- CPU: {m.get('cpu_model', '?')} ({m.get('cpu_mhz', '?')} MHz, cache {m.get('cache', '?')}), {m.get('cores')} cores")
    lines.append(f"- Memory: {m.get('memory_gib', '?')} GiB; kernel {m.get('kernel')}; VTK {m.get('vtk_version', '?')}")
    lines.append(
        f"- meray: commit {b.get('commit', '?')}" + (" with uncommitted changes" if b.get("tracked_changes") else "")
        + f", {b.get('build_type', '?')} build in `{b.get('build_dir')}`"
    )
    lines.append(
        f"- Load average (1 min) at start / end: {doc['loadavg_start']:.2f} / {doc['loadavg_end']:.2f} "
        "(the machine is shared with other jobs: hence the min–max spreads)"
    )
    lines.append(
        f"- **Threads**: meray {cfg['threads']} (SetNumberOfThreads); VTK ray cast mapper {cfg['threads']} "
        f"(SetNumberOfThreads; its default here is {doc.get('vtk_default_threads', '?')}); ZSweep is single-threaded"
    )
    lines += ["", "## Setup", ""]
    lines.append("- Scenes: " + "; ".join(s["label"] for s in cfg["scenes"]) + ".")
    lines.append(
        "- Image sizes: " + "; ".join(f"{scene_short(doc, k)} {', '.join(f'{z}²' for z in v)}" for k, v in cfg["sizes"].items())
        + ". Repeats: " + ", ".join(f"{scene_short(doc, k)} {v}" for k, v in cfg.get("scene_repeats", {}).items())
        + f" (the Reference integrator: {cfg['reference_repeats']}), renderer order rotated every repeat."
    )
    lines.append(
        f"- Transfer functions: **dense** — `meray.default_property`, 3-node colour ramp, opacity 0 → 1 over the "
        f"scalar range, ScalarOpacityUnitDistance = {DENSE_UNIT_FRACTION:g} × bounding-box diagonal (the whole mesh "
        f"contributes); **sparse** — the same colours, opacity 0 except three narrow tents "
        + ", ".join(f"at {c:g} ± {h:g} of the range (peak {p:g})" for c, h, p in SPARSE_TENTS)
        + f", unit distance {SPARSE_UNIT_FRACTION:g} × diagonal (thin opaque iso-layers, 11 opacity nodes); "
        f"**sparse10** — the same colours and unit distance, one opacity tent (peak 1) placed on each mesh so that "
        f"{SPARSE10_VISIBLE:.0%} of its cells have a non-zero opacity somewhere (`meray.bench.sparse10_tent`), "
        "the rest empty space."
    )
    visible = {}
    for r in doc.get("summary", []):
        if r["renderer"].startswith("meray") and not r["renderer"].endswith("-noskip") and "visible_cells" in r:
            visible.setdefault((r["scene"], r["function"]), r["visible_cells"] / r["cells"])
    if visible:
        lines.append(
            "- Cells meray walks (empty-space skipping, `GetLastVisibleCellCount()`): "
            + "; ".join(f"{scene_short(doc, k[0])} {k[1]} {v:.1%}" for k, v in sorted(visible.items()))
            + ". `-noskip` rows: `SetSkipEmptyCells(0)`, every cell walked (the same image)."
        )
    lines.append(
        f"- Camera: perspective (view angle {VIEW_ANGLE:g}°), azimuth {CAMERA_AZIMUTH:g}°, elevation "
        f"{CAMERA_ELEVATION:g}°, fitted to the bounds. **First frame**: a fresh process and mapper "
        "(preprocessing included). **Later frame**: after `Azimuth("
        f"{LATER_AZIMUTH_STEP:g})`. VTK Bunyk: `AutoAdjustSampleDistances` off, ImageSampleDistance 1."
    )
    lines.append(
        f"- meray rows: `SetRayOffset({RAY_OFFSET:g})` (rays through pixel corners, as VTK's) and "
        f"`SetMaximumOpacity({MAXIMUM_OPACITY:g})` (no early ray termination: the Reference is the "
        "exact integral; VTK's Bunyk stops rays at opacity 0.99, hard-coded)."
    )
    lines.append(
        "- meray rows: `RenderToImage()` into preallocated float arrays, no window. VTK rows: "
        "`vtkRenderWindow::Render()` + `WaitForCompletion()` of an offscreen window (Xvfb/Mesa) whose "
        "GL context exists already."
    )
    lines.append(
        "- **CPU s**: user + system seconds of the worker process during the frame, all threads "
        "(less sensitive to the other jobs on the machine than wall time; 2 threads: ideally 2 × wall). "
        "**aux B/tet**: meray's own count (`GetAuxiliaryBytes()`, which includes the pre-integration "
        "table) per tetrahedron. **peak ΔRSS**: the worker process' peak RSS after both frames minus its "
        "RSS before creating the mapper (each renderer in its own process; the only memory figure for VTK)."
    )
    lines.append(
        f"- **Errors** against the reference image (`{REFERENCE}`: split at the transfer-function nodes, "
        "adaptive Gauss-Kronrod in long double, same camera as the later frame), per pixel the largest "
        "channel difference of the image over black, in units of 1/255, over the pixels covered by either "
        "image: RMSE (over channels), 99th percentile and maximum. † VTK's images are read back from an "
        "8-bit window: their errors include 8-bit quantisation and VTK's display helper's resampling by up "
        "to half a pixel (docs/robustness.md, bug 9). **covered px**: meray, rays with "
        "a non-zero path length; VTK, non-zero pixels. **defective px**: meray, path length off the "
        f"reference's by more than {PATH_TOLERANCE:g} × diagonal (or coverage differs); VTK, coverage "
        f"differs where the brighter image is ≥ {COVER_THRESHOLD:g}/255."
    )
    choice = doc.get("integrator_choice")
    if choice and choice["integrators"]:
        lines += ["", "## Choice of the default integrator", ""]
        lines.append(
            "meray EME with each integrator over every scene, transfer function and size measured "
            f"({choice['complete_groups']} groups with all integrators): the worst maximum error, and "
            "the later-frame median time summed over those groups relative to Linear. The default must "
            "be the fastest integrator whose maximum error stays ≤ 1/255 everywhere."
        )
        lines += ["", "| integrator | worst max error (1/255) | where | worst RMSE | Σ later-frame wall time ÷ Linear | Σ later-frame CPU time ÷ Linear | ≤ 1/255 everywhere |", "|---|---|---|---|---|---|---|"]
        for c in choice["integrators"]:
            rel = f"{c['relative_to_linear']:.2f}" if c["relative_to_linear"] else "—"
            rel_cpu = f"{c['cpu_relative_to_linear']:.2f}" if c.get("cpu_relative_to_linear") else "—"
            lines.append(
                f"| {c['renderer']} | {fmt_err(c['worst_max_error'])} | {c['worst_group'] or '—'} | {fmt_err(c['worst_rmse'])} | {rel} | {rel_cpu} | {'yes' if c['qualifies'] else 'no'} |"
            )
        lines += ["", f"Fastest qualifying (Reference excluded): **{choice['fastest_qualifying']}**."]
    summary = [r for r in doc["summary"]]
    lines += ["", "## Tables in the thesis' layout", ""]
    lines.append("Later-frame median seconds (first frame in parentheses) per image size, as in Pina's Tables 6–10, with our renderers as rows.")
    keys = []
    for r in summary:
        k = (r["scene"], r["function"])
        if k not in keys:
            keys.append(k)
    for scene, function in keys:
        rows = [r for r in summary if r["scene"] == scene and r["function"] == function]
        sizes = sorted({r["size"] for r in rows})
        cells = rows[0].get("cells")
        lines += ["", f"### {scene_short(doc, scene)}, {function} TF" + (f" ({cells:,} tets)" if cells else ""), ""]
        lines.append("| renderer | " + " | ".join(f"{z}²" for z in sizes) + " | max error (largest size) |")
        lines.append("|---|" + "---|" * (len(sizes) + 1))
        for renderer in doc["config"]["renderers"]:
            mine = {r["size"]: r for r in rows if r["renderer"] == renderer}
            if not mine:
                continue
            cells_txt = []
            for z in sizes:
                r = mine.get(z)
                cells_txt.append(f"{r['later']['median']:.2f} ({r['first']['median']:.2f})" if r and "later" in r else "—")
            big = mine[max(mine)].get("metrics", {}) if mine else {}
            lines.append(f"| {renderer} | " + " | ".join(cells_txt) + f" | {fmt_err(big.get('max_error'))} |")
    lines += ["", "## All results", ""]
    lines += results_table(doc, summary)
    if doc.get("notes"):
        lines += ["", "## Notes", ""]
        lines += [f"- {note}" for note in doc["notes"]]
    if doc.get("plot"):
        lines += ["", "## Run time against error", ""]
        lines.append("Later-frame median time against the maximum error (1/255, log scale; 0 is drawn at the "
                     "bottom edge, 1e-6) per scene and transfer function (the first scene at every size, the others "
                     "at their largest); the line is the Pareto "
                     "front (no renderer both faster and more accurate).")
        lines += ["", f"![run time against error]({doc['plot']})"]
    lines.append("")
    with open(path, "w") as f:
        f.write("\n".join(lines))


def pareto(points):
    """Indices of the points (time, error) not dominated by a faster and not less accurate one."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], float("inf")
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def write_plot(path, doc):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    summary = [r for r in doc["summary"] if "later" in r and "metrics" in r]
    # Every size of the first scene (the large one), the largest size of the others.
    first_scene = doc["config"]["scenes"][0]["key"] if doc["config"]["scenes"] else None
    panels = []
    for r in summary:
        k = (r["scene"], r["function"])
        if r["scene"] == first_scene:
            if (r["scene"], r["function"], r["size"]) not in panels:
                panels.append((r["scene"], r["function"], r["size"]))
        elif k not in [p[:2] for p in panels]:
            size = max(x["size"] for x in summary if (x["scene"], x["function"]) == k)
            panels.append((k[0], k[1], size))
    if not panels:
        return False
    cols = min(4, len(panels))
    rows_n = (len(panels) + cols - 1) // cols
    fig, axes = plt.subplots(rows_n, cols, figsize=(4.6 * cols, 4.2 * rows_n), squeeze=False)
    colors = {"meray-ME": "tab:blue", "meray-EME": "tab:green", "vtk-bunyk": "tab:orange", "vtk-zsweep": "tab:red"}
    markers = {"linear": "o", "thesis": "v", "preint": "s", "homogeneous": "D", "reference": "*"}
    floor = 1e-6  # errors below (the Reference: 0) are drawn here
    for ax, (scene, function, size) in zip(axes.flat, panels):
        rows = [r for r in summary if (r["scene"], r["function"], r["size"]) == (scene, function, size)]
        pts = []
        for r in rows:
            name = r["renderer"]
            err = max(r["metrics"]["max_error"], floor)
            t = r["later"]["median"]
            pts.append((t, err))
            family = "vtk-bunyk" if name.startswith("vtk-bunyk") else "-".join(name.split("-")[:2])
            marker = markers.get(name.split("-")[-1], "^") if name.startswith("meray") else ("P" if "zsweep" in name else "X")
            ax.scatter([t], [err], color=colors.get(family, "gray"), marker=marker, s=40, zorder=3)
            ax.annotate(name.replace("meray-", "").replace("vtk-", ""), (t, err), fontsize=6, xytext=(3, 2), textcoords="offset points")
        front = pareto(pts)
        ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], color="black", lw=0.8, drawstyle="steps-post", zorder=2)
        ax.axhline(1.0, color="gray", ls=":", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(floor * 0.7, None)
        ax.set_title(f"{scene_short(doc, scene)}, {function}, {size}²", fontsize=9)
        ax.set_xlabel("later frame, s (median)")
        ax.set_ylabel("max error vs Reference (1/255)")
        ax.grid(which="both", alpha=0.3)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def build_parser():
    parser = Parser(
        prog="meray bench", description=__doc__.split("\n")[0],
        epilog="The full run of docs/benchmarks.md: see its 'Regenerate with' command.",
    )
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--from-json", metavar="JSON", help="rewrite benchmarks.md/.png from a previous benchmarks.json without measuring")
    parser.add_argument("--quick", action="store_true", help="smoke test: rt n=4, 32², 1 repeat, output in a temporary folder")
    parser.add_argument("--repeats", type=int, default=None, help="repeats per measurement (default 3; quick: 1)")
    parser.add_argument("--scene-repeats", nargs="+", default=[], metavar="SCENE=N",
                        help="repeats of one scene instead of --repeats, e.g. rt=3")
    parser.add_argument("--reference-repeats", type=int, default=1, help="repeats of the slow Reference integrator (default 1)")
    parser.add_argument("--n", type=int, default=None, help="vtkRTAnalyticSource cells per axis (default 60: 1.08M tets; quick: 4)")
    parser.add_argument("--holes-max-volume", type=float, default=2e-5, help="TetGen's -a for the mesh with cavities (default 2e-5)")
    parser.add_argument("--sizes", type=int, nargs="+", default=None, help="image sizes (default 128 256 512 1024; quick: 32)")
    parser.add_argument("--rt-sizes", type=int, nargs="+", default=None, help="image sizes of the rt scene (default: --sizes)")
    parser.add_argument("--scenes", nargs="+", choices=SCENES, default=None, help="default all; quick: rt")
    parser.add_argument("--functions", nargs="+", choices=FUNCTIONS, default=FUNCTIONS, help="transfer functions (default both)")
    parser.add_argument("--sparse-sizes", type=int, nargs="+", default=None, help="restrict the sparse TF to these image sizes (default: all)")
    parser.add_argument("--sparse-scenes", nargs="+", choices=SCENES, default=None, help="scenes the sparse TF is run on (default all)")
    parser.add_argument("--renderers", nargs="+", choices=ALL_RENDERERS, default=ALL_RENDERERS)
    parser.add_argument("--threads", type=int, default=2, help="threads for meray and VTK's ray cast mapper (default 2)")
    parser.add_argument("--walk", choices=WALKS, default="auto",
                        help="meray's walk: the widest vectorised one the CPU and mesh allow (auto, "
                        "avx512: the default), four lanes at most (avx2) or scalar")
    parser.add_argument("--preint-size", type=int, default=128, help="meray's pre-integration table size (default 128)")
    parser.add_argument("--zsweep-max-size", type=int, default=512, help="ZSweep only at sizes up to this (default 512)")
    parser.add_argument("--zsweep-limit", type=float, default=150.0, help="skip further ZSweep repeats of a group once one took longer (s)")
    parser.add_argument("--timeout", type=float, default=1800.0, help="per-worker timeout (s)")
    parser.add_argument("--note", action="append", default=[], help="note for the report (repeatable; also with --from-json)")
    parser.add_argument("--output-dir", default=None, help="default <repository>/docs (quick: a temporary folder)")
    return parser


def finish_doc(doc, out_dir):
    doc["summary"] = summarise(doc["runs"], [tuple(g) for g in doc["config"]["groups"]], doc["config"]["renderers"])
    doc["integrator_choice"] = integrator_choice(doc["summary"])
    doc.pop("plot", None)
    if write_plot(os.path.join(out_dir, "benchmarks.png"), doc):
        doc["plot"] = "benchmarks.png"
    with open(os.path.join(out_dir, "benchmarks.json"), "w") as f:
        json.dump(doc, f, indent=1)
    write_markdown(os.path.join(out_dir, "benchmarks.md"), doc)


def _configuration(args, parser):
    """The run's sizes, scenes and folders, --quick's defaults applied and every value checked
    (a bad one is a usage error)."""
    quick = args.quick
    c = argparse.Namespace(quick=quick)
    c.repeats = args.repeats if args.repeats is not None else (1 if quick else 3)
    c.n = args.n if args.n is not None else (4 if quick else 60)
    c.sizes = args.sizes if args.sizes is not None else ([32] if quick else [128, 256, 512, 1024])
    c.scenes = args.scenes or (["rt"] if quick else SCENES)
    for value, what in ((c.repeats, "--repeats"), (c.n, "--n"), (args.threads, "--threads"), (args.reference_repeats, "--reference-repeats")):
        if value < 1:
            parser.error(f"{what} must be at least 1")
    if any(z < 1 or z > 8192 for z in c.sizes + (args.rt_sizes or [])):
        parser.error("image sizes must be in [1, 8192]")
    if not 2 <= args.preint_size <= 8192:
        parser.error("--preint-size must be in [2, 8192]")
    c.scene_repeats = {s: c.repeats for s in c.scenes}
    for item in args.scene_repeats:
        name, _, value = item.partition("=")
        if name not in c.scene_repeats or not value.isdigit() or int(value) < 1:
            parser.error(f"--scene-repeats: expected SCENE=N with a scene of --scenes and N >= 1, got '{item}'")
        c.scene_repeats[name] = int(value)
    c.out_dir = args.output_dir or (tempfile.mkdtemp(prefix="meray-bench-") if quick else benchtools.docs_dir())
    os.makedirs(c.out_dir, exist_ok=True)
    c.build_dir = benchtools.build_dir()
    c.cache_dir = os.path.join(c.build_dir or tempfile.gettempdir(), "benchmark-cache")
    os.makedirs(c.cache_dir, exist_ok=True)
    n = c.n
    c.scene_defs = {
        "rt": {"key": "rt", "short": f"RTAnalytic n={n}", "label": f"{SCENE_LABELS['rt']}, n={n} ({5 * n ** 3:,} tets, point scalars)"},
        "combustion": {"key": "combustion", "short": "combustion", "label": SCENE_LABELS["combustion"] + " (215,040 tets)"},
        "limb": {"key": "limb", "short": "limb", "label": SCENE_LABELS["limb"] + " (58,977 tets)"},
        "holes": {"key": "holes", "short": "TetGen holes", "label": SCENE_LABELS["holes"] + f", `tetgen -pq1.5a{args.holes_max_volume:g}Q`"},
    }
    return c


def _groups(args, c):
    """The (scene, function, size) groups measured, and each scene's image sizes."""
    sparse_scenes = args.sparse_scenes or c.scenes
    groups, scene_sizes = [], {}
    for scene in c.scenes:
        zs = (args.rt_sizes or c.sizes) if scene == "rt" else c.sizes
        scene_sizes[scene] = zs
        for function in args.functions:
            if function != "dense" and scene not in sparse_scenes:
                continue
            for z in zs:
                if function != "dense" and args.sparse_sizes and z not in args.sparse_sizes:
                    continue
                groups.append((scene, function, z))
    return groups, scene_sizes


def _plan(args, c, groups, renderers):
    """The measurements in order: scene by scene (the first scene is complete first), repeats
    inside a scene, the renderers rotated between repeats."""
    plan = []
    for scene in c.scenes:
        for rep in range(c.scene_repeats[scene]):
            for g in [g for g in groups if g[0] == scene]:
                order = renderers[rep % len(renderers):] + renderers[: rep % len(renderers)]
                if rep == 0 and REFERENCE in order:  # the reference image first: errors as we go
                    order.remove(REFERENCE)
                    order.insert(0, REFERENCE)
                for renderer in order:
                    if renderer.endswith("-reference") and rep >= args.reference_repeats:
                        continue
                    if renderer == "vtk-zsweep" and g[2] > args.zsweep_max_size:
                        continue
                    plan.append((rep, g, renderer))
    return plan


def _meray_line(result):
    """What a meray measurement's progress line adds: memory, lost rays, the walk."""
    lost = max(result["first"]["lost_rays"], result["later"]["lost_rays"])
    missing = benchtools.missing_rays(result)
    extra = (f", aux {result['meray_bytes']['auxiliary'] / result['cells']:.1f} B/tet"
             + (f", LOST RAYS {lost}" if lost else "")
             + (f", MISSING RAYS {missing}" if missing else ""))
    later = result["later"]
    extra += f", walk: {later['walk']}"
    if later["walk"] in VECTOR_LANES and later["steps"]:
        integrated = later["vector_integrations"]
        extra += (f" ({100 * later['vector_steps'] / later['steps']:.1f} % of steps in lanes, "
                  f"{later['vector_exact_steps']} exact, "
                  f"{100 * integrated['lanes'] / later['steps']:.1f} % integrated in lanes)")
    elif later["scalar_walk_reason"]:
        extra += f" ({later['scalar_walk_reason']})"
    return extra


def _score(result, rgb, path, references, g, renderer):
    """The image's error against the group's Reference (once it has one): the line's words."""
    if renderer == REFERENCE and g not in references:
        references[g] = (rgb, path)
    if g not in references:
        return ""
    ref_rgb, ref_path = references[g]
    result["metrics"] = image_metrics(rgb, path if path.size else None, ref_rgb, ref_path,
                                      result["diagonal"], quantised=not renderer.startswith("meray"))
    mt = result["metrics"]
    return f", error RMSE {mt['rmse']:.3g} max {mt['max_error']:.3g}/255, defective {mt['defective_pixels']}"


def _from_json(args):
    with open(args.from_json) as f:
        doc = json.load(f)
    out_dir = args.output_dir or os.path.dirname(os.path.abspath(args.from_json))
    os.makedirs(out_dir, exist_ok=True)
    doc["notes"] = doc.get("notes", []) + args.note
    finish_doc(doc, out_dir)
    print(f"meray bench: rewrote {out_dir}/benchmarks.md from {args.from_json}")
    return 0


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)

    if args.worker:
        benchtools.emit_result(worker(json.loads(args.worker)))
        return 0
    if args.from_json:
        return _from_json(args)
    if any(r.startswith("vtk-") for r in args.renderers):
        try:
            status = benchtools.rerun_under_xvfb([sys.executable, "-m", "meray.bench"] + argv)
        except OSError as e:
            print(f"meray bench: error: {e}", file=sys.stderr)
            return 1
        if status is not None:
            return status

    c = _configuration(args, parser)
    groups, scene_sizes = _groups(args, c)
    renderers = list(args.renderers)
    if REFERENCE not in renderers:
        print(f"meray bench: warning: {REFERENCE} not among the renderers: no error figures", flush=True)
    plan = _plan(args, c, groups, renderers)
    image_dir = tempfile.mkdtemp(prefix="meray-bench-images-")
    out_dir, scene_defs, scene_repeats = c.out_dir, c.scene_defs, c.scene_repeats

    command = "bin/meray bench" + (" " + " ".join(shlex.quote(a) for a in argv) if argv else "")
    print(f"meray bench: {len(plan)} measurements in {len(groups)} groups, repeats "
          f"{', '.join(f'{k} {v}' for k, v in scene_repeats.items())}, "
          f"{args.threads} thread(s), output in {out_dir}", flush=True)
    machine = benchtools.machine_description()
    build = benchtools.build_description(c.build_dir) if c.build_dir else {}
    env = benchtools.worker_env()
    start = time.perf_counter()
    load_start = os.getloadavg()[0]
    results, notes, skipped, references = [], list(args.note), set(), {}

    def make_doc(results, notes, seconds):
        return {
            "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "command": command,
            "machine": machine,
            "build": build,
            "loadavg_start": load_start,
            "loadavg_end": os.getloadavg()[0],
            "vtk_default_threads": next((r.get("vtk_default_threads") for r in results if "vtk_default_threads" in r), None),
            "config": {
                "quick": c.quick, "repeats": c.repeats, "scene_repeats": scene_repeats,
                "reference_repeats": args.reference_repeats, "n": c.n,
                "sizes": scene_sizes, "scenes": [scene_defs[s] for s in c.scenes], "functions": args.functions,
                "groups": groups, "renderers": renderers, "threads": args.threads, "preint_size": args.preint_size,
                "zsweep_max_size": args.zsweep_max_size,
                "camera": {"azimuth": CAMERA_AZIMUTH, "elevation": CAMERA_ELEVATION, "view_angle": VIEW_ANGLE,
                           "later_azimuth_step": LATER_AZIMUTH_STEP},
            },
            "notes": notes,
            "total_seconds": seconds,
            "runs": results,
        }
    partial_path = os.path.join(out_dir, "benchmarks.partial.json")
    # The lines below stay on stdout as they were; on a terminal a bar on stderr adds the rate.
    bar = Progress("meray bench", total=len(plan), unit="runs")
    for i, (rep, g, renderer) in enumerate(plan):
        bar.update(i)
        scene, function, size = g
        tag = f"rep {rep + 1}/{scene_repeats[scene]} {scene_defs[scene]['short']} {function} {size}² {renderer}"
        elapsed = time.perf_counter() - start
        eta = f", ETA {benchtools.fmt_duration(elapsed / i * (len(plan) - i))}" if i else ""
        prefix = f"[{i + 1:3d}/{len(plan)} {benchtools.fmt_duration(elapsed)}{eta}]"
        if (g, renderer) in skipped:
            bar.print(f"{prefix} {tag}: skipped")
            continue
        image_out = os.path.join(image_dir, f"{i}.npz")
        spec = {"scene": scene, "function": function, "n": c.n, "size": size, "renderer": renderer,
                "threads": args.threads, "repeat": rep, "preint_size": args.preint_size, "walk": args.walk,
                "holes_max_volume": args.holes_max_volume, "cache_dir": c.cache_dir, "image_out": image_out}
        result = run_one(spec, args.timeout, env)
        del result["spec"]["image_out"]
        results.append(result)
        with open(partial_path, "w") as f:  # a crash or a stop loses no measurement:
            json.dump(make_doc(results, notes, time.perf_counter() - start), f)  # --from-json reads it
        if "error" in result:
            bar.print(f"{prefix} {tag}: FAILED: {result['error']}")
            if result.get("stderr"):
                bar.print("    " + result["stderr"].replace("\n", "\n    "))
            continue
        import numpy as np

        with np.load(image_out) as data:
            rgb, path = data["rgb"], data["path"]
        os.remove(image_out)
        extra = _score(result, rgb, path, references, g, renderer)
        if renderer.startswith("meray"):
            extra += _meray_line(result)
        bar.print(f"{prefix} {tag}: first {result['first']['seconds']:.2f} s, later {result['later']['seconds']:.2f} s, "
                  f"peak ΔRSS {result['peak_delta_bytes'] / 1e6:.0f} MB{extra}")
        if renderer == "vtk-zsweep" and result["worker_seconds"] > args.zsweep_limit:
            skipped.add((g, renderer))
            notes.append(f"ZSweep at {scene_defs[scene]['short']} {function} {size}² took {result['worker_seconds']:.0f} s in one "
                         f"measurement (> {args.zsweep_limit:g} s): its remaining repeats were skipped.")
    bar.close()
    shutil.rmtree(image_dir, ignore_errors=True)
    if "vtk-zsweep" in renderers and any(z > args.zsweep_max_size for z in c.sizes + (args.rt_sizes or [])):
        notes.append(f"ZSweep ran only at image sizes up to {args.zsweep_max_size}² (--zsweep-max-size).")

    doc = make_doc(results, notes, time.perf_counter() - start)
    finish_doc(doc, out_dir)
    os.remove(partial_path)
    failures = [r for r in results if "error" in r]
    lost = [r for r in results if "error" not in r and r["spec"]["renderer"].startswith("meray")
            and (max(r["first"]["lost_rays"], r["later"]["lost_rays"]) > 0
                 or benchtools.missing_rays(r) > 0)]
    print(f"meray bench: done in {benchtools.fmt_duration(doc['total_seconds'])}: {len(results)} measurements, {len(failures)} failed, "
          f"{len(lost)} with lost or missing rays; fastest integrator within 1/255 everywhere: "
          f"{doc['integrator_choice']['fastest_qualifying']}; wrote {out_dir}/benchmarks.md, .json"
          + (", .png" if doc.get("plot") else ""), flush=True)
    return 1 if failures or lost else 0


if __name__ == "__main__":
    sys.exit(main())
