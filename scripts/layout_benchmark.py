#!/usr/bin/env python3
"""Memory layout, settled by measurement (issue 6 item 4): neighbour packing and cell order.

On the benchmark's rt scene (tetrahedralised vtkRTAnalyticSource, n = 60: 1.08 M tets) at
1024², dense transfer function, the meray bench camera, 2 threads, both modes:

- neighbours packed (2 bytes per face here) or not (4 bytes): SetPackNeighbors;
- the cells and points in VTK's order (vtkDataSetTriangleFilter: cube by cube), sorted along a
  Morton (Z-order) curve of their centroids, or shuffled at random (no locality at all: what a
  mesh generator that ignores it produces; the packed neighbours then need 3 bytes).

Each configuration renders a first frame, then `--repeats` later frames (each after a 2-degree
azimuth step, alternating configurations frame by frame so that the machine's load affects all
alike); the table gives the median later-frame time and its ratio to the default (packed,
VTK's order), the auxiliary bytes per tet and the neighbour width.

Usage (VTK's Python, build tree on the path; no display needed):

  PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 scripts/layout_benchmark.py
"""

import argparse
import json
import os
import sys
import time

import numpy as np
from meray.progress import Progress

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def reorder(grid, order_cells, order_points):
    """A copy of the tetrahedral `grid` with cells and points in the given orders."""
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray, vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkUnstructuredGrid, VTK_TETRA

    conn = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
    points = vtk_to_numpy(grid.GetPoints().GetData())
    scalars = vtk_to_numpy(grid.GetPointData().GetScalars())
    new_id = np.empty(len(order_points), dtype=np.int64)
    new_id[order_points] = np.arange(len(order_points))
    cells = new_id[conn[order_cells]].astype(np.int64)
    out = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(points[order_points]), deep=True))
    out.SetPoints(pts)
    array = vtkCellArray()
    offsets = np.arange(0, 4 * len(cells) + 1, 4, dtype=np.int64)
    array.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True),
                  numpy_to_vtkIdTypeArray(cells.reshape(-1), deep=True))
    out.SetCells(VTK_TETRA, array)
    values = numpy_to_vtk(np.ascontiguousarray(scalars[order_points]), deep=True)
    values.SetName(grid.GetPointData().GetScalars().GetName())
    out.GetPointData().SetScalars(values)
    return out


def morton(xyz, bits=10):
    """Morton codes of points (scaled to [0, 2^bits) per axis)."""
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    q = ((xyz - lo) / np.maximum(hi - lo, 1e-300) * ((1 << bits) - 1)).astype(np.uint64)
    code = np.zeros(len(xyz), dtype=np.uint64)
    for b in range(bits):
        for a in range(3):
            code |= ((q[:, a] >> np.uint64(b)) & np.uint64(1)) << np.uint64(3 * b + a)
    return code


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=60)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--output-dir", default=os.path.join(ROOT, "docs"))
    args = parser.parse_args()

    import meray
    from meray import bench, benchtools
    from meray.options import MODES
    from vtkmodules.util.numpy_support import vtk_to_numpy

    t0 = time.perf_counter()
    grid = meray.data.rt_analytic(args.n)
    conn = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
    points = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64)
    rng = np.random.default_rng(7)
    orders = {
        "VTK order": grid,
        "Morton order": reorder(grid, np.argsort(morton(points[conn].mean(axis=1)), kind="stable"),
                                np.argsort(morton(points), kind="stable")),
        "shuffled": reorder(grid, rng.permutation(len(conn)), rng.permutation(len(points))),
    }
    print(f"meshes: {grid.GetNumberOfCells():,} tets, 3 orders ({time.perf_counter() - t0:.1f} s)", flush=True)
    prop, _ = bench.scene_property(meray, grid, "dense")
    configs = []
    for mode in ("EME", "ME"):
        for name, g in orders.items():
            for pack in ((1, 0) if name == "VTK order" else (1,)):
                configs.append({"mode": mode, "order": name, "pack": pack, "grid": g})
    # The lines stay on stdout; on a terminal a bar on stderr adds the rate and time left.
    bar = Progress("layout_benchmark", total=len(configs) * (1 + args.repeats), unit="frames")
    for c in configs:
        m = meray.vtkMERayVolumeMapper()
        m.SetInputData(c["grid"])
        m.SetMode(MODES[c["mode"]])
        m.SetPackNeighbors(c["pack"])
        m.SetNumberOfThreads(args.threads)
        m.SetRayOffset(bench.RAY_OFFSET)
        m.SetMaximumOpacity(bench.MAXIMUM_OPACITY)
        c["mapper"] = m
        c["volume"] = meray.make_volume(m, prop)
        c["camera"] = meray.fit_camera(grid.GetBounds(), azimuth=bench.CAMERA_AZIMUTH,
                                       elevation=bench.CAMERA_ELEVATION, view_angle=bench.VIEW_ANGLE)
        t = time.perf_counter()
        meray.render_array(m, c["volume"], c["camera"], args.size, args.size)
        c["first"] = time.perf_counter() - t
        c["later"] = []
        bar.advance()
        bar.print(f"first frame {c['mode']} {c['order']} pack={c['pack']}: {c['first']:.2f} s")
    for r in range(args.repeats):
        for c in configs:
            c["camera"].Azimuth(bench.LATER_AZIMUTH_STEP)
            t = time.perf_counter()
            meray.render_array(c["mapper"], c["volume"], c["camera"], args.size, args.size)
            c["later"].append(time.perf_counter() - t)
            bar.advance()
        bar.print(f"repeat {r + 1}/{args.repeats} done")
    bar.close()
    rows = []
    for c in configs:
        m = c["mapper"]
        rows.append({
            "mode": c["mode"], "order": c["order"], "packed": bool(c["pack"]),
            "first_seconds": c["first"], "later_seconds": c["later"],
            "later_median": benchtools.median(c["later"]),
            "neighbor_bytes_per_face": m.GetNeighborBytesPerFace(),
            "aux_bytes_per_tet": m.GetAuxiliaryBytes() / grid.GetNumberOfCells(),
            "neighbor_bytes_per_tet": m.GetNeighborBytes() / grid.GetNumberOfCells(),
            "steps": m.GetLastStepCount(), "lost_rays": m.GetLastLostRayCount(),
            "missing_rays": m.GetLastMissingRayCount(),
        })
    doc = {"date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "n": args.n,
           "tets": grid.GetNumberOfCells(), "size": args.size, "threads": args.threads,
           "repeats": args.repeats, "loadavg": os.getloadavg(), "rows": rows}
    os.makedirs(args.output_dir, exist_ok=True)
    with open(os.path.join(args.output_dir, "layout.json"), "w") as f:
        json.dump(doc, f, indent=1)
    lines = [
        "# Memory layout, measured",
        "",
        f"Written by `scripts/layout_benchmark.py` ({doc['date']}, load average {doc['loadavg'][0]:.2f} at the end). "
        f"Tetrahedralised vtkRTAnalyticSource n = {args.n} ({doc['tets']:,} tets), {args.size}², dense transfer "
        f"function, `meray bench`'s camera, {args.threads} threads; median of {args.repeats} later frames, the "
        "configurations alternating frame by frame. Ratio: to the default (packed neighbours, VTK's order) "
        "of the same mode.",
        "",
        "| mode | cell and point order | neighbours | bytes per face | later frame s (median) | ratio | first frame s | neighbour B/tet | aux B/tet | lost rays |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        base = next(r for r in rows if r["mode"] == row["mode"] and r["order"] == "VTK order" and r["packed"])
        lines.append(
            f"| {row['mode']} | {row['order']} | {'packed' if row['packed'] else 'int32'} | "
            f"{row['neighbor_bytes_per_face']} | {row['later_median']:.3f} | "
            f"{row['later_median'] / base['later_median']:.2f} | {row['first_seconds']:.2f} | "
            f"{row['neighbor_bytes_per_tet']:.2f} | {row['aux_bytes_per_tet']:.2f} | {row['lost_rays']} |")
    lines += [
        "",
        "Ratios within about 0.05 of 1 are within this machine's noise between alternating frames. "
        "meray keeps the input's own arrays (no reordered copy); the neighbour width is what "
        "`GetNeighborBytesPerFace()` reports for that order.",
        "",
    ]
    with open(os.path.join(args.output_dir, "layout.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
