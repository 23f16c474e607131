#!/usr/bin/env python3
"""Defective pixels per scene for meray ME / EME, VTK Bunyk and VTK ZSweep, judged by the exact
oracle, plus what exactness costs and buys (a float-only build of the same traversal).

Every renderer draws the same mesh from the same vtkCamera with a homogeneous transfer function
(constant attenuation sigma, constant white colour), so a pixel's opacity is alpha = 1 -
exp(-sigma L) for its path length L inside the mesh. The exact L of every pixel's ray comes
from the CGAL oracle (build/bin/TestDefectOracle, Testing/Cxx/ExactOracle.h), computed on the
view-frame coordinates meray itself walks on (the mapper's camera transform is rebuilt here
with the same double operations). A pixel is defective when

- path (meray only): the mapper's path length (float32 output of RenderToImage) differs from
  the exact one by more than float32 rounding (2^-24 relative) + 1e-9 relative (the 1e-9
  test on the double lengths of the walk itself is in ctest: TestRobustness);
- image (every renderer): its 8-bit opacity differs from 1 - exp(-sigma L) by more than one
  8-bit step (1/255). For VTK, whose rays need not pass through exactly the same sub-pixel
  positions, a relaxed count also accepts any exact value of the 3x3 pixel neighbourhood.

Rays that lie within a boundary face plane have several correct answers (one per consistent
perturbation); any of them is accepted. meray renders with RayOffset 0, i.e. rays through pixel
corners like VTK's Bunyk, so the axis views put rays exactly on grid vertices, edges and faces.

Usage (VTK's Python; without a DISPLAY it re-runs itself under `xvfb-run -a` for VTK's mappers):

  /usr/bin/python3 scripts/defects.py            # writes docs/defects.{md,json}
  ... --sizes 512 --scenes rt-axis --repeats 3 --out /tmp/d   # a subset

The float-only build is build-float/ (cmake -DMERAY_FILTERED_ONLY=ON); without it the float
columns are left out. Progress goes to stdout (one line per render).
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIGMA_FRACTION = 1.0  # sigma = SIGMA_FRACTION / (longest chord estimate): alpha stays <~ 0.7

SCENES = [
    {
        "name": "rt-axis",
        "mesh": ["rt", 32],
        "camera": "axis",
        "what": "RTAnalytic 32^3, 5 tets/cube (163,840), parallel along z, pixel corners on the "
        "vertex lattice (every 8 px at 512^2, 16 at 1024^2), edges and face diagonals",
    },
    {
        "name": "grid6-axis",
        "mesh": ["grid6", 24],
        "camera": "axis",
        "what": "24^3 cubes, 6 tets/cube (82,944), parallel along z, pixel corners on vertices, "
        "edges and face diagonals",
    },
    {
        "name": "grid6o-axis",
        "mesh": ["grid6o", 24],
        "camera": "axis",
        "what": "as grid6-axis, with every tet positively oriented (VTK's convention); grid6 "
        "keeps the split's mixed orientations (a stress scene of its own)",
    },
    {
        "name": "rt-edge111",
        "mesh": ["rt", 32],
        "camera": "edge111",
        "what": "RTAnalytic 32^3, parallel along the (1,1,1) cube diagonals (the 5-tet split's "
        "inner edges), rays on the projected lattice up to the camera's rounding",
    },
    {
        "name": "grid6-edge110",
        "mesh": ["grid6", 24],
        "camera": "edge110",
        "what": "6 tets/cube 24^3, parallel along the (1,1,0) face diagonals",
    },
    {
        "name": "rt-oblique",
        "mesh": ["rt", 32],
        "camera": "oblique",
        "what": "RTAnalytic 32^3, perspective, azimuth 30, elevation 20 (the benchmark view)",
    },
    {
        "name": "rt-inside",
        "mesh": ["rt", 32],
        "camera": "inside",
        "what": "RTAnalytic 32^3, perspective eye inside the mesh at a grid vertex, 70 deg",
    },
    {
        "name": "rt-hex-axis",
        "mesh": ["rt-hex", 32],
        "camera": "axis",
        "what": "RTAnalytic 32^3 as its 32,768 voxels (not tetrahedralised), parallel along z, "
        "pixel corners on the vertex lattice, edges and quad diagonals; meray only (VTK's Bunyk "
        "and ZSweep render tetrahedra only)",
    },
    {
        "name": "chamber-tet-oblique",
        "mesh": ["chamber-tet", 0],
        "camera": "oblique",
        "what": "the combustion chamber tetrahedralised (vtkDataSetTriangleFilter, 215,040 tets: "
        "the bundled mesh of `meray render`), perspective, azimuth 30, elevation 20: the VTK "
        "comparison for chamber-hex-oblique (another boundary split, so other exact lengths). "
        "2 of its tets are inverted (vtkDataSetTriangleFilter on 2 tangled hexahedra): the "
        "mesh overlaps itself there, the oracle's crossings do not balance on the rays through "
        "the fold and on those within one pixel of them (no single exact length: left out, "
        "below; the chamber's 2 tangled hexahedra, which the mapper warns about)",
    },
    {
        "name": "chamber-hex-oblique",
        "mesh": ["chamber-hex", 0],
        "camera": "oblique",
        "what": "the combustion chamber as its 43,008 curvilinear hexahedra (warped quads, the "
        "oracle splits them as meray does), perspective, azimuth 30, elevation 20; meray only",
    },
]
RENDERERS = ["meray-ME", "meray-EME", "vtk-bunyk", "vtk-zsweep"]
if os.environ.get("MERAY_DEFECTS_RENDERERS"):
    RENDERERS = os.environ["MERAY_DEFECTS_RENDERERS"].split(",")
FLOAT_RENDERERS = ["float-ME", "float-EME"]


# --------------------------------------------------------------------------------------------
# Scenes (also used by the workers)
# --------------------------------------------------------------------------------------------
def import_meray(build):
    sys.path.insert(0, os.path.join(build, "lib", "python3", "dist-packages"))
    # The oracle's scene and result formats, shared with the tests (never the tests themselves).
    sys.path.insert(0, os.path.join(ROOT, "Testing", "Support"))
    import meray

    return meray


def grid6(n, oriented=False):
    """n^3 unit cubes centred on the origin, each split into the 6 tets around its diagonal
    (half of them negatively oriented, unless `oriented`: then all follow VTK's convention)."""
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import VTK_TETRA, vtkCellArray, vtkUnstructuredGrid

    half = n // 2
    r = np.arange(n + 1, dtype=np.float64) - half
    z, y, x = np.meshgrid(r, r, r, indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1).astype(np.float32)
    idx = lambda i, j, k: (k * (n + 1) + j) * (n + 1) + i  # noqa: E731
    i, j, k = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    corner = [idx(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)) for c in range(8)]
    paths = [(0, 1, 3, 7), (0, 1, 5, 7), (0, 2, 3, 7), (0, 2, 6, 7), (0, 4, 5, 7), (0, 4, 6, 7)]
    cells = np.stack([np.stack([corner[c] for c in p], axis=1) for p in paths], axis=1)
    cells = cells.reshape(-1, 4).astype(np.int64)
    if oriented:
        p = pts.astype(np.float64)[cells]
        det = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0])
        flip = det < 0
        cells[flip, 1], cells[flip, 2] = cells[flip, 2].copy(), cells[flip, 1].copy()
    grid = vtkUnstructuredGrid()
    points = vtkPoints()
    points.SetData(numpy_to_vtk(pts, deep=True))
    grid.SetPoints(points)
    conn = np.hstack([np.full((len(cells), 1), 4, dtype=np.int64), cells]).ravel()
    ca = vtkCellArray()
    ca.SetCells(len(cells), numpy_to_vtkIdTypeArray(conn, deep=True))
    grid.SetCells(VTK_TETRA, ca)
    scalars = numpy_to_vtk((pts[:, 0] + 2 * pts[:, 1] + 3 * pts[:, 2]).astype(np.float32), deep=True)
    scalars.SetName("s")
    grid.GetPointData().SetScalars(scalars)
    return grid


def load_mesh(meray, spec):
    kind, n = spec
    if kind == "rt":
        return meray.data.rt_analytic(n)
    if kind == "grid6":
        return grid6(n)
    if kind == "grid6o":
        return grid6(n, oriented=True)
    if kind == "rt-hex":
        return meray.data.rt_analytic(n, tetrahedra=False)
    if kind == "chamber-tet":
        return meray.data.combustion_chamber(tetrahedra=True)
    if kind == "chamber-hex":
        return meray.data.combustion_chamber(tetrahedra=False)
    raise ValueError(kind)


def make_camera(kind, bounds):
    from vtkmodules.vtkRenderingCore import vtkCamera, vtkRenderer

    c = [0.5 * (bounds[2 * a] + bounds[2 * a + 1]) for a in range(3)]
    size = max(bounds[2 * a + 1] - bounds[2 * a] for a in range(3))
    cam = vtkCamera()
    if kind == "axis":
        # Exact: identity rotation, translation by the centre, parallel scale a power of two.
        cam.SetParallelProjection(1)
        cam.SetFocalPoint(*c)
        cam.SetPosition(c[0], c[1], c[2] + 4 * size)
        cam.SetViewUp(0, 1, 0)
        cam.SetParallelScale(2.0 ** math.ceil(math.log2(0.8 * size)))
    elif kind in ("edge111", "edge110"):
        d = (1, 1, 1) if kind == "edge111" else (1, 1, 0)
        cam.SetParallelProjection(1)
        cam.SetFocalPoint(*c)
        cam.SetPosition(*[c[a] + 4 * size * d[a] for a in range(3)])
        cam.SetViewUp(0, 0, 1) if kind == "edge110" else cam.SetViewUp(0, 1, 0)
        cam.OrthogonalizeViewUp()
        cam.SetParallelScale(2.0 ** math.ceil(math.log2(0.8 * size)))
    elif kind == "oblique":
        ren = vtkRenderer()
        cam.SetViewAngle(30.0)
        ren.SetActiveCamera(cam)
        ren.ResetCamera(bounds)
        cam.Azimuth(30.0)
        cam.Elevation(20.0)
        cam.OrthogonalizeViewUp()
        ren.ResetCamera(bounds)
    elif kind == "inside":
        cam.SetViewAngle(70.0)
        eye = [c[0] + 3.0, c[1] + 2.0, c[2] + 5.0]
        cam.SetPosition(*eye)
        cam.SetFocalPoint(bounds[0], bounds[2], bounds[4])
        cam.SetViewUp(0, 1, 0)
        cam.OrthogonalizeViewUp()
    else:
        raise ValueError(kind)
    ren = vtkRenderer()
    ren.SetActiveCamera(cam)
    ren.ResetCameraClippingRange(bounds)
    if kind == "inside":
        cam.SetClippingRange(1e-3, 10 * size)
    return cam


def scene_property(meray, sigma, srange):
    # VTK convention: attenuation = opacity value / unit distance (here 1); colour white.
    lo, hi = srange
    return meray.transfer_property(
        [(lo, (1.0, 1.0, 1.0)), (hi, (1.0, 1.0, 1.0))], [(lo, sigma), (hi, sigma)], 1.0
    )


# --------------------------------------------------------------------------------------------
# Worker: one renderer, one scene, one size
# --------------------------------------------------------------------------------------------
def worker(meray, spec):
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkFloatArray
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
    from vtkmodules.vtkRenderingCore import (
        vtkRenderer,
        vtkRenderWindow,
        vtkVolume,
        vtkWindowToImageFilter,
    )
    from vtkmodules.vtkRenderingVolume import (
        vtkUnstructuredGridHomogeneousRayIntegrator,
        vtkUnstructuredGridLinearRayIntegrator,
        vtkUnstructuredGridVolumeRayCastMapper,
        vtkUnstructuredGridVolumeZSweepMapper,
    )

    from meray.options import MODES

    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(spec["vtu"])
    reader.Update()
    grid = reader.GetOutput()
    bounds = grid.GetBounds()
    camera = make_camera(spec["camera"], bounds)
    size = spec["size"]
    prop = scene_property(meray, spec["sigma"], grid.GetPointData().GetScalars().GetRange())
    r = spec["renderer"]
    out = {"renderer": r, "frames": []}
    if r.startswith("meray") or r.startswith("float"):
        mapper = meray.vtkMERayVolumeMapper()
        mapper.CountMissingRaysOn()
        mapper.SetMode(MODES[r.split("-")[1]])
        mapper.SetRayOffset(0.0)
        mapper.SetInputData(grid)
        volume = vtkVolume()
        volume.SetMapper(mapper)
        volume.SetProperty(prop)
        rgba, length = vtkFloatArray(), vtkFloatArray()
        for f in range(spec["repeats"] + 1):
            if not mapper.RenderToImage(volume, camera, size, size, rgba, length):
                raise RuntimeError(mapper.GetLastErrorMessage())
            out["frames"].append(
                {
                    "seconds": mapper.GetLastRenderSeconds(),
                    "ray_seconds": mapper.GetLastRaySeconds(),
                    "predicates": mapper.GetLastPredicateCount(),
                    "exact": mapper.GetLastExactPredicateCount(),
                    "lost": mapper.GetLastLostRayCount(),
                    "missing": mapper.GetLastMissingRayCount(),
                }
            )
        alpha = vtk_to_numpy(rgba).reshape(size, size, 4)[:, :, 3].astype(np.float64)
        np.save(spec["prefix"] + "-alpha.npy", alpha)
        np.save(spec["prefix"] + "-length.npy", vtk_to_numpy(length).reshape(size, size))
    else:
        window = vtkRenderWindow()
        window.SetOffScreenRendering(1)
        window.SetMultiSamples(0)
        window.SetSize(size, size)
        ren = vtkRenderer()
        ren.SetBackground(0.0, 0.0, 0.0)
        window.AddRenderer(ren)
        window.Render()
        ren.SetActiveCamera(camera)
        if r == "vtk-bunyk":
            mapper = vtkUnstructuredGridVolumeRayCastMapper()
            mapper.SetAutoAdjustSampleDistances(0)
            mapper.SetImageSampleDistance(1.0)
            # The linear integrator, as in test_image_agreement (with the homogeneous one
            # every pixel saturated here; the default pre-integration table is approximate).
            mapper.SetRayIntegrator(vtkUnstructuredGridLinearRayIntegrator())
        else:
            mapper = vtkUnstructuredGridVolumeZSweepMapper()
            mapper.SetRayIntegrator(vtkUnstructuredGridHomogeneousRayIntegrator())
        mapper.SetInputData(grid)
        volume = vtkVolume()
        volume.SetMapper(mapper)
        volume.SetProperty(prop)
        ren.AddVolume(volume)
        for f in range(spec["repeats"] + 1):
            t = time.perf_counter()
            window.Render()
            window.WaitForCompletion()
            out["frames"].append({"seconds": time.perf_counter() - t})
        grab = vtkWindowToImageFilter()
        grab.SetInput(window)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.Update()
        rgb = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars()).reshape(size, size, 3)
        # White emission over black: red = alpha (premultiplied), 8 bits.
        np.save(spec["prefix"] + "-alpha.npy", rgb[:, :, 0].astype(np.float64) / 255.0)
    return out


# --------------------------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------------------------
def write_scene(path, grid, camera, size):
    """The oracle's scene file for ``grid`` seen by ``camera`` at size^2 rays through pixel
    corners (RayOffset 0, as VTK's Bunyk casts them)."""
    import meray
    import oracle_scenes

    oracle_scenes.write_scene(path, grid, meray.grid_ray_view(grid, camera, size, size,
                                                              ray_offset=0.0))


def neighbourhood(a, fn):
    import numpy as np

    p = np.pad(a, 1, mode="edge")
    stack = [p[1 + dj : 1 + dj + a.shape[0], 1 + di : 1 + di + a.shape[1]] for dj in (-1, 0, 1) for di in (-1, 0, 1)]
    return fn(np.stack(stack), axis=0)


def judge(exact, sigma, alpha, length=None):
    """Defect counts of one image against the exact lengths (h x w x 3: L0, Lmin, Lmax)."""
    import numpy as np

    # NaN: the oracle's crossings did not balance there (no exact length); every comparison
    # with it is False, so such pixels count neither as covered nor as defective.
    lo, hi = exact[:, :, 1], exact[:, :, 2]
    a_lo, a_hi = 1.0 - np.exp(-sigma * lo), 1.0 - np.exp(-sigma * hi)
    step = 1.0 / 255.0
    a8 = np.round(alpha * 255.0) / 255.0
    image = (a8 < a_lo - step) | (a8 > a_hi + step)
    relaxed = (a8 < neighbourhood(a_lo, np.min) - step) | (a8 > neighbourhood(a_hi, np.max) + step)
    res = {
        "image_defects": int(image.sum()),
        "image_defects_relaxed": int(relaxed.sum()),
        "covered_pixels": int((hi > 0).sum()),
        "ambiguous_pixels": int((hi > lo).sum()),
    }
    if length is not None:
        L = length.astype(np.float64)
        tol = (2.0**-24 + 1e-9) * np.maximum(hi, 1e-300) + 1e-30
        path = (L < lo - tol) | (L > hi + tol)
        # Ambiguous rays: one of the answers, not just inside their range.
        amb = hi > lo + tol
        near = (np.abs(L - lo) <= tol) | (np.abs(L - hi) <= tol) | (np.abs(L - exact[:, :, 0]) <= tol)
        path |= amb & ~near
        res["path_defects"] = int(path.sum())
        if os.environ.get("MERAY_DEFECTS_DEBUG"):
            for j, i in zip(*np.nonzero(path)):
                window = exact[max(0, j - 1):j + 2, max(0, i - 1):i + 2, 0]
                print(f"  path defect at pixel ({i}, {j}): meray {L[j, i]!r}, exact [{lo[j, i]!r}, "
                      f"{hi[j, i]!r}], {int(np.isnan(window).sum())} unbalanced neighbours", flush=True)
        res["max_path_error"] = float(np.nanmax(np.abs(L - np.clip(L, lo, hi)))) if L.size else 0.0
    return res


def run(args):
    import numpy as np
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    build = os.path.abspath(args.build)
    float_build = os.path.abspath(args.float_build)
    have_float = os.path.isdir(os.path.join(float_build, "lib", "python3", "dist-packages", "meray"))
    meray = import_meray(build)
    import oracle_scenes
    from meray import benchtools

    oracle = os.path.join(build, "bin", "TestDefectOracle")
    work = tempfile.mkdtemp(prefix="meray-defects-")
    renderers = RENDERERS + (FLOAT_RENDERERS if have_float else [])
    if args.renderers:
        renderers = [r for r in args.renderers if have_float or not r.startswith("float")]
    doc = {
        "sizes": args.sizes,
        "repeats": args.repeats,
        "float_build": have_float,
        "scenes": [],
        "started": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
        "meray_commit": benchtools.git_commit(ROOT),
    }
    if args.append and os.path.exists(args.out + ".json"):
        # Re-run some scenes into an existing table: keep the others (and their notes).
        # With --renderers only those renderers' cells are replaced: the others are merged in.
        old = json.load(open(args.out + ".json"))
        keep = [s for s in old["scenes"] if args.renderers or s["name"] not in (args.scenes or [])]
        doc["scenes"] = keep
        note = {"scenes": args.scenes, "at": doc["started"], "commit": doc["meray_commit"]}
        if args.renderers:
            note["renderers"] = renderers
            note["sizes"] = args.sizes
        doc["appended"] = old.get("appended", []) + [note]
        doc["started"], doc["meray_commit"] = old["started"], old["meray_commit"]
        doc["sizes"] = sorted(set(old["sizes"]) | set(args.sizes))
        doc["float_build"] = old["float_build"] or have_float
        doc["seconds"] = old.get("seconds", 0)
    t_start = time.perf_counter()
    from meray.progress import Progress

    # The lines stay on stdout; on a terminal a bar on stderr adds the rate and time left.
    chosen = [s for s in SCENES if not args.scenes or s["name"] in args.scenes]
    bar = Progress("defects", total=len(chosen) * len(args.sizes), unit="images")
    for scene in chosen:
        grid = load_mesh(meray, scene["mesh"])
        vtu = os.path.join(work, scene["name"] + ".vtu")
        writer = vtkXMLUnstructuredGridWriter()
        writer.SetFileName(vtu)
        writer.SetInputData(grid)
        writer.SetDataModeToAppended()
        writer.Write()
        b = grid.GetBounds()
        diag = math.sqrt(sum((b[2 * a + 1] - b[2 * a]) ** 2 for a in range(3)))
        sigma = SIGMA_FRACTION / diag
        entry = {**scene, "cells": grid.GetNumberOfCells(), "sigma": sigma, "results": {}}
        previous = next((x for x in doc["scenes"] if x["name"] == scene["name"]), None)
        if args.renderers and previous:
            entry["results"] = previous["results"]
        for size in args.sizes:
            camera = make_camera(scene["camera"], b)
            scene_path = os.path.join(work, f"{scene['name']}-{size}.scene")
            out_path = os.path.join(work, f"{scene['name']}-{size}.oracle")
            write_scene(scene_path, grid, camera, size)
            t = time.perf_counter()
            subprocess.run([oracle, "--scene", scene_path, "--out", out_path, "--threads", "2"], check=True, stdout=subprocess.DEVNULL)
            exact, unbalanced = oracle_scenes.read_result(out_path)
            exact = exact.copy()  # writable
            # Rays within one pixel of an unbalanced one pass by the fold where the mesh overlaps
            # itself: there the boundary's inside length and the sum of the cells' chords differ
            # (an invalid mesh has no single exact answer). Left out too, for every renderer.
            fold = np.isnan(exact[:, :, 0])
            near = np.zeros_like(fold)
            if fold.any():
                padded = np.pad(fold, 1)
                for dj in (0, 1, 2):
                    for di in (0, 1, 2):
                        near |= padded[dj:dj + fold.shape[0], di:di + fold.shape[1]]
                near &= ~fold
                exact[near] = np.nan
            bar.print(f"[{time.perf_counter() - t_start:7.0f} s] {scene['name']} {size}: oracle {time.perf_counter() - t:.0f} s, "
                      f"{int((exact[:, :, 2] > 0).sum())} covered, {int((exact[:, :, 2] > exact[:, :, 1]).sum())} ambiguous, "
                      f"{unbalanced} unbalanced", flush=True)
            per = entry["results"].get(str(size), {})
            per["oracle_unbalanced"] = int(unbalanced)
            per["oracle_near_unbalanced"] = int(near.sum())
            for r in renderers:
                if r.startswith("vtk") and not oracle_scenes.is_tetrahedral(grid):
                    per[r] = {"skipped": "tetrahedra only"}
                    continue
                if r == "vtk-zsweep" and (
                    size > args.zsweep_max_size or (scene["camera"] == "inside" and not args.zsweep_inside)
                ):
                    continue  # ZSweep with the eye inside the mesh is too slow for a run (minutes a frame): opt in
                prefix = os.path.join(work, f"{scene['name']}-{size}-{r}")
                spec = {
                    "renderer": r,
                    "build": float_build if r.startswith("float") else build,
                    "vtu": vtu,
                    "camera": scene["camera"],
                    "size": size,
                    "sigma": sigma,
                    "repeats": args.repeats if not r.startswith("vtk") else (0 if r == "vtk-zsweep" else 1),
                    "prefix": prefix,
                }
                t = time.perf_counter()
                limit = args.zsweep_timeout if r == "vtk-zsweep" else 3600
                command = [sys.executable, __file__, "--worker", json.dumps(spec)]
                proc = benchtools.run_worker(command, timeout=limit)
                if proc.timed_out:
                    # The worker is killed; its cell says so (not "not run").
                    per[r] = {"timeout": limit}
                    bar.print(f"[{time.perf_counter() - t_start:7.0f} s] {scene['name']} {size} {r}: "
                              f"did not finish in {limit} s (killed)", flush=True)
                    continue
                if proc.returncode != 0:
                    bar.print(proc.stderr[-2000:], flush=True)
                    per[r] = {"error": proc.stderr[-500:]}
                    continue
                info = benchtools.last_result(proc.stdout)
                alpha = np.load(prefix + "-alpha.npy")
                length = np.load(prefix + "-length.npy") if os.path.exists(prefix + "-length.npy") else None
                res = judge(exact, sigma, alpha, length)
                frames = info["frames"][1:] or info["frames"]
                res["median_seconds"] = benchtools.median([f["seconds"] for f in frames])
                if "predicates" in frames[0]:
                    res["predicates"] = int(frames[-1]["predicates"])
                    res["exact_predicates"] = int(frames[-1]["exact"])
                    res["lost_rays"] = int(frames[-1]["lost"])
                    res["missing_rays"] = int(frames[-1].get("missing", -1))
                    res["median_ray_seconds"] = benchtools.median(
                        [f["ray_seconds"] for f in frames])
                per[r] = res
                bar.print(f"[{time.perf_counter() - t_start:7.0f} s] {scene['name']} {size} {r}: "
                          f"{res.get('path_defects', '-')} path / {res['image_defects']} image "
                          f"({res['image_defects_relaxed']} relaxed) defects, {res['median_seconds']:.3f} s "
                          f"(worker {time.perf_counter() - t:.0f} s)", flush=True)
            entry["results"][str(size)] = per
            bar.advance()
        doc["scenes"] = [x for x in doc["scenes"] if x["name"] != entry["name"]] + [entry]
        order = [x["name"] for x in SCENES]
        doc["scenes"].sort(key=lambda x: order.index(x["name"]) if x["name"] in order else 99)
        json.dump(doc, open(args.out + ".json", "w"), indent=1)
        write_markdown(args.out + ".md", doc)
    bar.close()
    if not args.append:
        doc["seconds"] = time.perf_counter() - t_start
    json.dump(doc, open(args.out + ".json", "w"), indent=1)
    write_markdown(args.out + ".md", doc)


def timing(args):
    """Exact vs float-only render times, interleaved (exact, float, exact, float, ...) so that
    load from other processes on the machine hits both builds alike."""
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    build, float_build = os.path.abspath(args.build), os.path.abspath(args.float_build)
    meray = import_meray(build)
    from meray import benchtools

    work = tempfile.mkdtemp(prefix="meray-timing-")
    rows = []
    for scene in SCENES:
        if args.scenes and scene["name"] not in args.scenes:
            continue
        grid = load_mesh(meray, scene["mesh"])
        vtu = os.path.join(work, scene["name"] + ".vtu")
        writer = vtkXMLUnstructuredGridWriter()
        writer.SetFileName(vtu)
        writer.SetInputData(grid)
        writer.Write()
        b = grid.GetBounds()
        sigma = SIGMA_FRACTION / math.sqrt(sum((b[2 * a + 1] - b[2 * a]) ** 2 for a in range(3)))
        for size in args.sizes:
            for mode in ("EME", "ME"):
                times = {"meray": [], "float": []}
                fractions = []
                for _ in range(args.timing_rounds):
                    for kind in ("meray", "float"):
                        prefix = os.path.join(work, f"{scene['name']}-{size}-{kind}-{mode}")
                        spec = {"renderer": f"{kind}-{mode}", "build": build if kind == "meray" else float_build,
                                "vtu": vtu, "camera": scene["camera"], "size": size, "sigma": sigma,
                                "repeats": args.repeats, "prefix": prefix}
                        command = [sys.executable, __file__, "--worker", json.dumps(spec)]
                        proc = benchtools.run_worker(command)
                        if proc.returncode != 0:
                            raise RuntimeError(f"{spec['renderer']} worker failed:\n"
                                               + benchtools.tail(proc.stderr))
                        frames = benchtools.last_result(proc.stdout)["frames"][1:]
                        times[kind].append(benchtools.median([f["seconds"] for f in frames]))
                        if kind == "meray":
                            fractions.append(frames[-1]["exact"] / max(1, frames[-1]["predicates"]))
                row = {"scene": scene["name"], "size": size, "mode": mode,
                       "exact_seconds": benchtools.median(times["meray"]),
                       "float_seconds": benchtools.median(times["float"]),
                       "exact_all": times["meray"], "float_all": times["float"],
                       "exact_path_fraction": fractions[-1]}
                rows.append(row)
                print(f"timing {scene['name']} {size} {mode}: exact {row['exact_seconds']:.3f} s, float-only "
                      f"{row['float_seconds']:.3f} s, exact/float {row['exact_seconds'] / row['float_seconds']:.3f}", flush=True)
    doc = {"rounds": args.timing_rounds, "repeats": args.repeats, "rows": rows,
           "started": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())}
    json.dump(doc, open(args.out + "-timing.json", "w"), indent=1)
    L = ["# Exact vs float-only render time (interleaved)\n",
         f"Written by `scripts/defects.py --timing` ({doc['started']}): per row {args.timing_rounds} rounds of "
         f"(exact build, float-only build), each the median of {args.repeats} frames after a first one "
         "(`GetLastRenderSeconds`); the row shows the medians over rounds. 2 shared cores: other "
         "processes may run; interleaving spreads their load over both builds.\n",
         "| scene | size | mode | exact-path fraction | exact s | float-only s | exact ÷ float |",
         "|---|---|---|---|---|---|---|"]
    for r in rows:
        L.append(f"| {r['scene']} | {r['size']}² | {r['mode']} | {r['exact_path_fraction']:.2e} | {r['exact_seconds']:.3f} | "
                 f"{r['float_seconds']:.3f} | {r['exact_seconds'] / r['float_seconds']:.3f} |")
    open(args.out + "-timing.md", "w").write("\n".join(L) + "\n")


def write_markdown(path, doc):
    L = []
    L.append("# Defective pixels: meray vs VTK, judged by the exact oracle\n")
    L.append(
        f"Written by `scripts/defects.py` (meray {doc['meray_commit']}, {doc['started']}, "
        f"{doc.get('seconds', 0) / 60:.0f} min). Homogeneous transfer function (constant "
        "attenuation sigma = 1 / mesh diagonal, white), so alpha = 1 - exp(-sigma L); the exact L "
        "of each pixel's ray comes from the CGAL oracle (`TestDefectOracle`, "
        "`Testing/Cxx/ExactOracle.h`) on the view-frame coordinates meray walks on.\n"
    )
    L.append(
        "- **path**: meray's path length (float32 from `RenderToImage`) differs from the exact "
        "one by more than float32 rounding + 1e-9 relative. (The 1e-9 test on the walk's double "
        "lengths is ctest's `TestRobustness`.)\n"
        "- **image**: 8-bit opacity differs from 1 - exp(-sigma L) by more than one 8-bit step; "
        "*relaxed* (in parentheses) also accepts the exact values of the 3x3 neighbourhood, for "
        "renderers whose rays may sit at other sub-pixel positions (VTK).\n"
        "- Rays within a boundary face plane accept every consistent answer ('ambiguous').\n"
        "- meray renders with `RayOffset` 0 (rays through pixel corners, as VTK's Bunyk).\n"
    )
    for a in doc.get("appended", []):
        scenes = ", ".join(a["scenes"] or ["all"])
        if a.get("renderers"):
            sizes = ", ".join(f"{z}²" for z in a["sizes"])
            L.append(f"Scenes {scenes}: {', '.join(a['renderers'])} at {sizes} run at {a['at']} (meray {a['commit']}), merged into the table.\n")
        else:
            L.append(f"Scenes {scenes} (re-)run at {a['at']} (meray {a['commit']}).\n")
    sizes = doc["sizes"]
    L.append("## Defective pixels\n")
    head = "| scene | cells | size | covered px | meray ME path / image | meray EME path / image | VTK Bunyk image (relaxed) | VTK ZSweep image (relaxed) |"
    if doc["float_build"]:
        head += " float-only ME path / image | float-only EME path / image |"
    L.append(head)
    L.append("|" + "---|" * (head.count("|") - 1))
    for s in doc["scenes"]:
        for size in sizes:
            per = s["results"].get(str(size))
            if not per:
                continue
            any_r = next((v for v in per.values() if isinstance(v, dict) and "covered_pixels" in v), {})

            def m(r):
                v = per.get(r)
                if not v:
                    return "—"
                if "error" in v:
                    return "error"
                return f"{v['path_defects']} / {v['image_defects']}"

            def vt(r):
                v = per.get(r)
                if not v:
                    # Not run at this size because a smaller size already timed out: say so.
                    for z in sizes:
                        w = s["results"].get(str(z), {}).get(r) or {}
                        if z < size and "timeout" in w:
                            return f"not run ({z}² did not finish in {w['timeout'] / 60:.0f} min)"
                    return "—"
                if "error" in v:
                    return "error"
                if "timeout" in v:
                    return f"did not finish in {v['timeout'] / 60:.0f} min"
                if "skipped" in v:
                    return "n/a (tetrahedra only)"
                return f"{v['image_defects']} ({v['image_defects_relaxed']})"

            row = f"| {s['name']} | {s['cells']:,} | {size}² | {any_r.get('covered_pixels', 0):,} | {m('meray-ME')} | {m('meray-EME')} | {vt('vtk-bunyk')} | {vt('vtk-zsweep')} |"
            if doc["float_build"]:
                row += f" {m('float-ME')} | {m('float-EME')} |"
            L.append(row)
    for s in doc["scenes"]:
        for size in sizes:
            n = (s["results"].get(str(size)) or {}).get("oracle_unbalanced", 0)
            m = (s["results"].get(str(size)) or {}).get("oracle_near_unbalanced", 0)
            if n:
                L.append("")
                L.append(
                    f"{s['name']} {size}²: {n:,} pixels left out (not counted as covered or defective): "
                    "the oracle's boundary crossings do not balance on their rays, so they have no "
                    f"exact length; and {m:,} pixels next to them (within one pixel), whose rays pass by "
                    "the fold where the mesh overlaps itself: there the boundary's inside length and "
                    "the sum of the cells' chords differ, so they have no single exact length either "
                    "(all renderers alike)."
                )
    L.append("")
    L.append(
        "— : not run. *did not finish in N min*: the ZSweep worker was killed after N minutes "
        "(`--zsweep-timeout`; ZSweep with the eye inside the mesh runs only with "
        "`--zsweep-inside`). *n/a (tetrahedra only)*: VTK's Bunyk and ZSweep render tetrahedra "
        "only, and the hexahedral scenes are rendered by meray as they are (not "
        "tetrahedralised; a tetrahedralisation has another boundary surface, hence other exact "
        "lengths). VTK's mappers do not handle an eye inside the mesh: those rows show it. ZSweep "
        "times are single frames.\n"
    )
    L.append("Scenes:\n")
    for s in doc["scenes"]:
        L.append(f"- **{s['name']}**: {s['what']}.")
    L.append("")
    L.append("## The price of robustness\n")
    L.append(
        "Exact-path fraction: side tests whose double result was within the error bound, so that "
        "the exact expansion decided (`GetLastExactPredicateCount` / `GetLastPredicateCount`). "
        "Time: median `GetLastRenderSeconds` over the repeats after a first frame, exact build "
        "vs the float-only build (`-DMERAY_FILTERED_ONLY=ON`, `build-float/`: the side tests "
        "trust the double sign), same machine, same scenes, run one after the other while "
        "other processes shared the 2 cores: see `defects-timing.md` for an interleaved "
        "comparison.\n"
    )
    head = "| scene | size | mode | side tests | exact path | fraction | exact s | float-only s | float ÷ exact |"
    L.append(head)
    L.append("|" + "---|" * (head.count("|") - 1))
    for s in doc["scenes"]:
        for size in sizes:
            per = s["results"].get(str(size))
            if not per:
                continue
            for mode in ("ME", "EME"):
                v = per.get(f"meray-{mode}")
                if not v or "predicates" not in v:
                    continue
                fv = per.get(f"float-{mode}") or {}
                frac = v["exact_predicates"] / max(1, v["predicates"])
                fs = fv.get("median_seconds")
                ratio = f"{fs / v['median_seconds']:.3f}" if fs else "—"
                fs_txt = f"{fs:.3f}" if fs else "—"
                L.append(
                    f"| {s['name']} | {size}² | {mode} | {v['predicates']:,} | {v['exact_predicates']:,} | "
                    f"{frac:.2e} | {v['median_seconds']:.3f} | {fs_txt} | {ratio} |"
                )
    L.append("")
    open(path, "w").write("\n".join(L) + "\n")


def main():
    if len(sys.argv) > 2 and sys.argv[1] == "--worker":
        spec = json.loads(sys.argv[2])
        meray = import_meray(spec["build"])
        from meray import benchtools

        benchtools.emit_result(worker(meray, spec))
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--float-build", default=os.path.join(ROOT, "build-float"))
    parser.add_argument("--sizes", type=int, nargs="+", default=[512, 1024])
    parser.add_argument("--scenes", nargs="*", default=None)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--zsweep-max-size", type=int, default=1024)
    parser.add_argument("--out", default=os.path.join(ROOT, "docs", "defects"))
    parser.add_argument("--append", action="store_true", help="replace/add --scenes in an existing --out table")
    parser.add_argument("--renderers", nargs="+", default=None,
                        help="only these renderers (with --append: merged into the existing cells)")
    parser.add_argument("--zsweep-timeout", type=float, default=3600.0,
                        help="seconds before a ZSweep worker is killed (its cell then says so)")
    parser.add_argument("--zsweep-inside", action="store_true",
                        help="also run ZSweep with the eye inside the mesh (use --zsweep-timeout)")
    parser.add_argument("--timing", action="store_true", help="only the interleaved exact vs float-only timing")
    parser.add_argument("--timing-rounds", type=int, default=3)
    parser.add_argument("--markdown-only", action="store_true", help="rewrite --out .md from its .json")
    args = parser.parse_args()
    if args.markdown_only:
        write_markdown(args.out + ".md", json.load(open(args.out + ".json")))
    elif args.timing:
        timing(args)
    else:
        import_meray(os.path.abspath(args.build))
        from meray import benchtools

        if any(r.startswith("vtk") for r in args.renderers or RENDERERS):
            try:
                status = benchtools.rerun_under_xvfb([sys.executable, os.path.abspath(__file__)]
                                                     + sys.argv[1:])
            except OSError as e:
                sys.exit(f"defects: error: {e}")
            if status is not None:
                sys.exit(status)
        run(args)


if __name__ == "__main__":
    main()
