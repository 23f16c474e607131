#!/usr/bin/python3
"""Cells in the input's order against a space-filling order: the later and first frames of
meshes whose order is scattered (gmsh's Delaunay mesher) and of an ordered one, EME and ME, 1
and 2 threads, the same picture.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 scripts/cell_order_benchmark.py
        [--clscales 0.25 0.12] [--rt 60] [--size 1024] [--rounds 3] [--output docs/cell-order]

The gmsh meshes are gmsh's own tutorial t5 (mesh sizes, holes in volumes) meshed by Debian's
gmsh at each --clscale (gmsh -3 t5.geo -clscale C; the .geo from gmsh-doc), cached in
~/.cache/meray/gmsh/ (one gmsh thread: the same mesh every time); 0.12 gives 5.8 M tetrahedra in
about 5 minutes the first time. --rt adds
rt_analytic(n), whose order follows space (Auto keeps it), and the same mesh with its cells
shuffled. Each mesh is read once; every configuration is a mapper of its own, rendered in turn
(round by round, so that the machine's drift hits them alike): a first frame, then --rounds
later frames (a 2-degree azimuth step each); medians of the later frames' wall seconds.
Writes OUTPUT.md, OUTPUT.json and OUTPUT.png.
"""
import argparse
import gzip
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

import numpy as np

import meray
from meray import bench, benchtools

TUTORIAL = "/usr/share/doc/gmsh-doc/doc/gmsh/tutorial/t5.geo.gz"
ORDERS = {"Input": 1, "Auto": 0}


def gmsh_mesh(clscale):
    cache = os.path.expanduser(os.path.join("~", ".cache", "meray", "gmsh"))
    os.makedirs(cache, exist_ok=True)
    out = os.path.join(cache, f"t5-clscale{clscale}.msh")
    if os.path.exists(out):
        return out
    if not os.path.exists(TUTORIAL) or not shutil.which("gmsh"):
        sys.exit("cell_order_benchmark.py: needs Debian's gmsh and gmsh-doc "
                 "(apt-get install gmsh gmsh-doc)")
    geo = os.path.join(cache, "t5.geo")
    with gzip.open(TUTORIAL) as f, open(geo, "wb") as g:
        shutil.copyfileobj(f, g)
    print(f"meshing t5.geo at -clscale {clscale} with gmsh ...", flush=True)
    partial = out[:-len(".msh")] + ".partial.msh"  # gmsh picks the format by the extension
    subprocess.run(["gmsh", "-3", "-nt", "1", geo, "-clscale", str(clscale), "-o", partial],
                   check=True, stdout=subprocess.DEVNULL)
    os.replace(partial, out)
    return out


def tetrahedra_with_scalars(grid):
    """The grid's tetrahedra with point scalars s = x + 2y + 3z (a mesh without results)."""
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    from vtkmodules.vtkFiltersExtraction import vtkExtractCellsByType

    if not (vtk_to_numpy(grid.GetCellTypesArray()) == 10).all():
        ex = vtkExtractCellsByType()
        ex.SetInputData(grid)
        ex.AddCellType(10)
        ex.Update()
        grid = ex.GetOutput()
    p = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64)
    s = numpy_to_vtk(np.ascontiguousarray(p[:, 0] + 2 * p[:, 1] + 3 * p[:, 2]), deep=1)
    s.SetName("s")
    grid.GetPointData().SetScalars(s)
    return grid


def shuffled(grid, seed=1):
    """``grid`` with its cells in a random order (points and scalars as they are)."""
    from vtkmodules.util.numpy_support import numpy_to_vtkIdTypeArray, vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkUnstructuredGrid

    cells = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
    cells = cells[np.random.default_rng(seed).permutation(len(cells))]
    ca = vtkCellArray()
    ca.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 4 * len(cells) + 1, 4, dtype=np.int64), deep=1),
               numpy_to_vtkIdTypeArray(np.ascontiguousarray(cells.ravel()), deep=1))
    out = vtkUnstructuredGrid()
    out.SetPoints(grid.GetPoints())
    out.SetCells(10, ca)
    out.GetPointData().SetScalars(grid.GetPointData().GetScalars())
    return out


def measure(name, grid, args):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkFloatArray
    from vtkmodules.vtkRenderingCore import vtkRenderer, vtkVolume

    prop, _ = bench.scene_property(meray, grid, "dense")
    bounds = grid.GetBounds()
    rgba = vtkFloatArray()
    rgba.SetNumberOfComponents(4)
    rgba.SetNumberOfTuples(args.size * args.size)
    configs = []
    for threads in (2, 1):
        for mode in ("EME", "ME"):
            for order, value in ORDERS.items():
                m = meray.vtkMERayVolumeMapper()
                m.SetMode(bench.MODES[mode])
                m.SetIntegrator(bench.INTEGRATORS["preint"])
                m.SetNumberOfThreads(threads)
                m.SetRayOffset(bench.RAY_OFFSET)
                m.SetMaximumOpacity(bench.MAXIMUM_OPACITY)
                m.SetCellOrder(value)
                m.SetInputData(grid)
                v = vtkVolume()
                v.SetMapper(m)
                v.SetProperty(prop)
                configs.append({"threads": threads, "mode": mode, "order": order, "mapper": m,
                                "volume": v, "later": [], "later_rays": []})
    images = {}
    for r in range(args.rounds + 1):
        camera = meray.fit_camera(bounds, azimuth=bench.CAMERA_AZIMUTH + bench.LATER_AZIMUTH_STEP * r,
                                  elevation=bench.CAMERA_ELEVATION, view_angle=bench.VIEW_ANGLE)
        ren = vtkRenderer()
        ren.SetActiveCamera(camera)
        ren.ResetCameraClippingRange(bounds)
        for c in configs:
            t0 = time.perf_counter()
            if not c["mapper"].RenderToImage(c["volume"], camera, args.size, args.size, rgba):
                sys.exit(f"{name}: {c['mapper'].GetLastErrorMessage()}")
            wall = time.perf_counter() - t0
            s = meray.frame_statistics(c["mapper"])
            if s["lost_rays"] or s["missing_rays"] > 0:
                sys.exit(f"{name}: {s['lost_rays']} lost, {s['missing_rays']} missing rays")
            if r == 0:
                c.update(first=wall, cells_seconds=s["seconds"]["cells"],
                         topology_seconds=s["seconds"]["topology"],
                         reordered=s["cells_reordered"], spread=s["cell_spread"],
                         aux_per_cell=s["bytes"]["auxiliary"] / grid.GetNumberOfCells(),
                         neighbours_per_cell=s["bytes"]["neighbors"] / grid.GetNumberOfCells())
            else:
                c["later"].append(wall)
                c["later_rays"].append(s["seconds"]["rays"])
            if r == args.rounds:
                images[(c["threads"], c["mode"], c["order"])] = vtk_to_numpy(rgba).copy()
            print(f"{name} round {r}: {c['threads']} thread(s) {c['mode']} {c['order']}: "
                  f"{wall:.3f} s", flush=True)
    rows = []
    for c in configs:
        key = (c["threads"], c["mode"])
        diff = float(np.abs(images[key + ("Auto",)] - images[key + ("Input",)]).max())
        rows.append({k: v for k, v in c.items() if k not in ("mapper", "volume")} |
                    {"later_median": statistics.median(c["later"]),
                     "later_rays_median": statistics.median(c["later_rays"]),
                     "image_difference_to_input_order": diff})
    return rows


def write_plot(path, meshes):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    labels, width = [], 0.2
    for i, mesh in enumerate(meshes):
        for j, (mode, order) in enumerate((("EME", "Input"), ("EME", "Auto"), ("ME", "Input"),
                                           ("ME", "Auto"))):
            row = next(r for r in mesh["rows"] if r["threads"] == 2 and r["mode"] == mode
                       and r["order"] == order)
            ax.bar(i + (j - 1.5) * width, row["later_median"], width,
                   color=("#4c72b0" if mode == "EME" else "#dd8452"),
                   alpha=0.45 if order == "Input" else 1.0,
                   label=f"{mode}, {'input order' if order == 'Input' else 'Auto'}" if i == 0 else None)
        labels.append(f"{mesh['name']}\n{mesh['cells'] / 1e6:.2f} M tets")
    ax.set_xticks(range(len(meshes)))
    ax.set_xticklabels(labels, fontsize=8)
    ax.set_ylabel("later frame, s (median, 2 threads)")
    ax.set_title("Cell order: the input's against Auto (space-filling where scattered), 1024²")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clscales", type=float, nargs="*", default=[0.25, 0.12])
    parser.add_argument("--rt", type=int, default=60)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--output", default=os.path.join(benchtools.docs_dir(), "cell-order"))
    args = parser.parse_args()
    started = time.time()
    meshes = []
    sources = [(f"gmsh t5, -clscale {c}", lambda c=c: tetrahedra_with_scalars(
        meray.data.read_grid(gmsh_mesh(c)))) for c in args.clscales]
    if args.rt:
        sources.append((f"rt n = {args.rt}", lambda: meray.data.rt_analytic(args.rt)))
        sources.append((f"rt n = {args.rt}, cells shuffled",
                        lambda: shuffled(meray.data.rt_analytic(args.rt))))
    for name, load in sources:
        grid = load()
        meshes.append({"name": name, "cells": grid.GetNumberOfCells(),
                       "points": grid.GetNumberOfPoints(), "rows": measure(name, grid, args)})
        del grid
    command = ("PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 "
               "scripts/cell_order_benchmark.py " + " ".join(sys.argv[1:]))
    doc = {"command": command.strip(), "commit": benchtools.git_commit(benchtools.docs_dir()),
           "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
           "minutes": round((time.time() - started) / 60, 1),
           "machine": benchtools.machine_description(), "size": args.size, "rounds": args.rounds,
           "meshes": meshes}
    with open(args.output + ".json", "w") as f:
        json.dump(doc, f, indent=1)
    write_plot(args.output + ".png", meshes)
    machine = doc["machine"]
    lines = [
        "# Cell order: the input's against a space-filling order",
        "",
        f"Regenerate: `{doc['command']}` (commit `{doc['commit']}`, {doc['date']}, "
        f"{doc['minutes']} min). Machine: {machine.get('cpu_model', '')}, "
        f"{machine.get('cores', '')} cores.",
        "",
        f"{args.size}², `meray bench`'s dense transfer function and camera (a 2-degree azimuth "
        "step a frame), preint integrator, no early ray termination. **Input**: "
        "`SetCellOrderToInput()`, the cells as the file has them; **Auto** (the default): "
        "along a Morton curve of the centroids when consecutive cells lie more than 4 typical "
        f"edges apart at the median (**spread**), else as Input. Wall seconds of `RenderToImage`; "
        f"the later frame is the median of {args.rounds}, every configuration rendered in turn "
        "within each round. **cells s**: the first frame's cell conversion, the reordering "
        "included; **aux B/tet**: what the mapper holds beyond the grid (the reordered copy of "
        "the cells included). **max diff**: the largest difference of an RGBA channel between "
        "Auto's and Input's last image. Every frame had 0 lost and 0 missing rays.",
        "",
        "The gmsh meshes are gmsh's tutorial t5 meshed by gmsh 4.8.4 at `-clscale C`: the order "
        "its Delaunay mesher leaves. The rt mesh is `meray.data.rt_analytic` "
        "(vtkDataSetTriangleFilter's order, which follows space), and the same cells shuffled.",
        "",
        "![later frame by cell order](cell-order.png)",
        "",
        "| mesh | tets | threads | mode | order | spread | reordered | first frame s | cells s "
        "| later frame s | later / Input's | aux B/tet | max diff |",
        "| --- | ---: | ---: | --- | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for mesh in meshes:
        for r in mesh["rows"]:
            base = next(x for x in mesh["rows"] if x["threads"] == r["threads"]
                        and x["mode"] == r["mode"] and x["order"] == "Input")
            ratio = r["later_median"] / base["later_median"]
            spread = f"{r['spread']:.1f}" if r["spread"] else "-"
            lines.append(
                f"| {mesh['name']} | {mesh['cells']:,} | {r['threads']} | {r['mode']} | {r['order']} "
                f"| {spread} | {'yes' if r['reordered'] else 'no'} | {r['first']:.3f} | "
                f"{r['cells_seconds']:.3f} | {r['later_median']:.3f} | {ratio:.2f} | "
                f"{r['aux_per_cell']:.1f} | {r['image_difference_to_input_order']:.3g} |")
    lines.append("")
    with open(args.output + ".md", "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {args.output}.md, .json, .png")


if __name__ == "__main__":
    main()
