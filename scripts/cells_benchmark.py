#!/usr/bin/python3
"""Hexahedra against tetrahedra: the combustion chamber as its 43,008 hexahedra and as its
215,040 tetrahedra, rendered by vtkMERayVolumeMapper with the same camera and transfer
function, in one run, alternating the order of the renderers between repeats.

Per renderer and image size: median and min-max of the first frame (a fresh mapper:
topology included) and of a later frame (camera azimuth +2 degrees), auxiliary bytes per
cell (the mapper's own count), rays, cell steps, lost rays. Writes docs/cells.md,
docs/cells.json and docs/cells.png (the tetrahedral and hexahedral pictures, face and native
interpolation, and their differences from a reference sub-stepped 81 times per cell).

    PYTHONPATH=build/lib/python3/dist-packages:build/lib /usr/bin/python3 \
        scripts/cells_benchmark.py [--sizes 512 1024] [--repeats 5] [--threads 2]
"""

import argparse
import datetime
import json
import os
import sys
import time

import meray
from meray import benchtools
from meray.options import MODES
from meray.progress import Progress

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

RENDERERS = [
    # name, grid, mode, native interpolation
    ("tet EME", "tet", "EME", False),
    ("hex EME faces", "hex", "EME", False),
    ("hex EME native", "hex", "EME", True),
    ("tet ME", "tet", "ME", False),
    ("hex ME faces", "hex", "ME", False),
]


def measure(grid, mode, native, size, threads, prop, bounds):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetMode(MODES[mode])
    if native:
        m.SetCellInterpolationToNative()
    m.SetNumberOfThreads(threads)
    vol = meray.make_volume(m, prop)
    times = []
    for azimuth in (-40.0, -38.0):
        cam = meray.fit_camera(bounds, azimuth=azimuth, elevation=25.0, zoom=1.1)
        t = time.perf_counter()
        meray.render_array(m, vol, cam, size, size)
        times.append(time.perf_counter() - t)
        if m.GetLastLostRayCount() != 0 or m.GetLastMissingRayCount() != 0:
            raise RuntimeError(f"{mode}: {m.GetLastLostRayCount()} lost rays, "
                               f"{m.GetLastMissingRayCount()} missing rays")
    cells = grid.GetNumberOfCells()
    return {
        "first": times[0], "later": times[1],
        "aux_bytes_per_cell": m.GetAuxiliaryBytes() / cells,
        "neighbor_bytes_per_cell": m.GetNeighborBytes() / cells,
        "face_cache_bytes_per_cell": m.GetFaceCacheBytes() / cells,
        "rays": m.GetLastRayCount(), "steps": m.GetLastStepCount(),
        "lost": m.GetLastLostRayCount(), "missing": m.GetLastMissingRayCount(),
    }


def figure(grids, prop, bounds, threads, path, size=512):
    """Renders the pictures of docs/cells.png; returns the error table against the reference."""
    import numpy as np

    cam = meray.fit_camera(bounds, azimuth=-40.0, elevation=25.0, zoom=1.6)

    def image(which, native=False, tolerance=None, subdivisions=None):
        m = meray.vtkMERayVolumeMapper()
        m.SetInputData(grids[which])
        m.SetNumberOfThreads(threads)
        if native:
            m.SetCellInterpolationToNative()
        if tolerance is not None:
            m.SetCellInterpolationTolerance(tolerance)
            m.SetCellMaximumSubdivisions(subdivisions)
        return meray.render_array(m, meray.make_volume(m, prop), cam, size, size)

    reference = image("hex", True, 0.0, 3)
    images = {"tetrahedra (linear per tet)": image("tet"),
              "hexahedra, face interpolation (thesis)": image("hex"),
              "hexahedra, native (trilinear)": image("hex", True)}
    errors = {}
    mask = reference.max(axis=-1) > 0
    for name, im in images.items():
        d = np.abs(im - reference)[mask] * 255
        errors[name] = (float(np.sqrt(np.mean(d * d))), float(np.percentile(d, 99)),
                        float(d.max()))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return errors
    fig, axes = plt.subplots(2, 3, figsize=(13, 9), constrained_layout=True)
    for col, (name, im) in enumerate(images.items()):
        axes[0, col].imshow(meray.composite_over(im))
        axes[0, col].set_title(name, fontsize=10)
        diff = np.abs(im - reference)[..., :3].max(axis=-1) * 255
        shown = axes[1, col].imshow(diff, cmap="magma", vmin=0, vmax=4)
        axes[1, col].set_title(f"|difference| to the 81-step reference\nRMSE "
                               f"{errors[name][0]:.2f}/255, max {errors[name][2]:.1f}/255",
                               fontsize=10)
    for ax in axes.flat:
        ax.set_axis_off()
    fig.colorbar(shown, ax=axes[1, :], shrink=0.7, label="1/255 of full scale (max over RGB)")
    fig.suptitle("Combustion chamber: 215,040 tetrahedra vs 43,008 hexahedra (meray EME, 512²)")
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return errors


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[512, 1024])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--output-dir", default=os.path.join(ROOT, "docs"))
    args = parser.parse_args()

    grids = {"tet": meray.data.combustion_chamber(),
             "hex": meray.data.combustion_chamber(tetrahedra=False)}
    scalars = grids["hex"].GetPointData().GetScalars().GetRange()
    prop = meray.default_property(scalars)
    bounds = grids["hex"].GetBounds()
    results = {}
    # The lines stay on stdout; on a terminal a bar on stderr adds the rate and time left.
    with Progress("cells_benchmark", total=len(args.sizes) * args.repeats * len(RENDERERS),
                  unit="runs") as bar:
        for size in args.sizes:
            for repeat in range(args.repeats):
                order = RENDERERS if repeat % 2 == 0 else RENDERERS[::-1]
                for name, which, mode, native in order:
                    r = measure(grids[which], mode, native, size, args.threads, prop, bounds)
                    results.setdefault(f"{name}@{size}", []).append(r)
                    bar.print(f"[{size}^2 repeat {repeat + 1}/{args.repeats}] {name:16s} first "
                              f"{r['first']:.3f} s, later {r['later']:.3f} s")
                    bar.advance()

    commit = benchtools.git_commit(ROOT)
    machine = benchtools.machine_description()
    lines = [
        "# Hexahedra against tetrahedra: the combustion chamber",
        "",
        "Regenerate with (a few minutes):",
        "",
        "```",
        "PYTHONPATH=build/lib/python3/dist-packages:build/lib /usr/bin/python3 "
        "scripts/cells_benchmark.py",
        "```",
        "",
        f"Written by `scripts/cells_benchmark.py` on {datetime.date.today()} (commit {commit}), "
        f"{machine.get('cpu_model', '?')}, {machine['cores']} CPUs, "
        f"{args.threads} render threads, {args.repeats} repeats alternating the renderer order.",
        "Same camera (perspective, azimuth -40, elevation 25), same transfer function; first "
        "frame = fresh mapper (topology included), later frame = camera azimuth +2 degrees.",
        "Times: median (min-max) in seconds. Bytes: the mapper's auxiliary structures per cell.",
        "",
        "| renderer | cells | size | first frame | later frame | aux B/cell | neighbour B/cell "
        "| face cache B/cell | cell steps | lost rays |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    summary = {}
    for size in args.sizes:
        for name, which, mode, native in RENDERERS:
            runs = results[f"{name}@{size}"]
            first = benchtools.stats([r["first"] for r in runs])
            later = benchtools.stats([r["later"] for r in runs])
            row = {
                "renderer": name, "size": size, "cells": grids[which].GetNumberOfCells(),
                "first_median": first["median"], "first_min": first["min"],
                "first_max": first["max"], "later_median": later["median"],
                "later_min": later["min"], "later_max": later["max"],
                **{k: runs[-1][k] for k in ("aux_bytes_per_cell", "neighbor_bytes_per_cell",
                                            "face_cache_bytes_per_cell", "steps", "lost")},
            }
            summary[f"{name}@{size}"] = row
            lines.append(
                f"| {name} | {row['cells']:,} | {size}² | {row['first_median']:.3f} "
                f"({row['first_min']:.3f}-{row['first_max']:.3f}) | {row['later_median']:.3f} "
                f"({row['later_min']:.3f}-{row['later_max']:.3f}) | "
                f"{row['aux_bytes_per_cell']:.1f} | {row['neighbor_bytes_per_cell']:.1f} | "
                f"{row['face_cache_bytes_per_cell']:.1f} | {row['steps']:,} | {row['lost']} |")
    lines.append("")
    for size in args.sizes:
        tet = summary[f"tet EME@{size}"]
        hexa = summary[f"hex EME faces@{size}"]
        lines.append(f"At {size}²: hex EME (faces) / tet EME later-frame time = "
                     f"{hexa['later_median'] / tet['later_median']:.2f}, first frame "
                     f"{hexa['first_median'] / tet['first_median']:.2f}; auxiliary bytes for the "
                     f"whole mesh {hexa['aux_bytes_per_cell'] * hexa['cells'] / 2**20:.2f} MiB "
                     f"(hex) vs {tet['aux_bytes_per_cell'] * tet['cells'] / 2**20:.2f} MiB (tet).")
    lines.append("")
    os.makedirs(args.output_dir, exist_ok=True)
    errors = figure(grids, prop, bounds, args.threads, os.path.join(args.output_dir, "cells.png"))
    lines += ["Interpolation inside the hexahedra against a reference sub-stepped 81 times per "
              "cell (native, no tolerance), 512², in 1/255 of full scale (RGBA):", "",
              "| image | RMSE | 99th percentile | max |", "|---|---:|---:|---:|"]
    for name, (rmse, p99, worst) in errors.items():
        lines.append(f"| {name} | {rmse:.3f} | {p99:.3f} | {worst:.2f} |")
    lines += ["", "![tetrahedra, hexahedra with face and native interpolation, differences]"
              "(cells.png)", ""]
    with open(os.path.join(args.output_dir, "cells.md"), "w") as f:
        f.write("\n".join(lines))
    with open(os.path.join(args.output_dir, "cells.json"), "w") as f:
        json.dump({"commit": commit, "threads": args.threads, "repeats": args.repeats,
                   "rows": list(summary.values())}, f, indent=1)
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
