#!/usr/bin/python3
"""A time series on one mesh, as a CFD run writes it: what each step costs when a reader hands
the mapper a new grid (new arrays, the same cells) with new scalars every step.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 scripts/time_series_benchmark.py
        [--n 60] [--size 1024] [--steps 6] [--output docs/time-series]

--n is rt_analytic's size (5 n^3 tetrahedra: 60 gives the 1.08 M-tet benchmark mesh). Each
step deep-copies the mesh (a reader's new arrays) and scales the scalars; the camera stays.
Writes OUTPUT.md and OUTPUT.json.
"""
import argparse
import json
import os
import statistics
import sys
import time

import meray
from meray import benchtools


def step_grid(base, k):
    import vtk
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

    grid = vtk.vtkUnstructuredGrid()
    grid.DeepCopy(base)
    values = vtk_to_numpy(base.GetPointData().GetScalars()) * (1.0 + 0.05 * k)
    array = numpy_to_vtk(values, deep=True)
    array.SetName("step")
    grid.GetPointData().SetScalars(array)
    return grid


def measure(base, args, threads, prop, camera):
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetNumberOfThreads(threads)
    volume = meray.make_volume(mapper, prop)
    steps = []
    for k in range(args.steps):
        grid = step_grid(base, k)
        mapper.SetInputData(grid)
        t0 = time.perf_counter()
        meray.render_array(mapper, volume, camera, args.size, args.size)
        wall = time.perf_counter() - t0
        s = meray.frame_statistics(mapper)
        if s["lost_rays"] or s["missing_rays"] > 0:
            sys.exit(f"time_series_benchmark.py: step {k}: {s['lost_rays']} lost, "
                     f"{s['missing_rays']} missing rays")
        steps.append({"step": k, "wall": wall, "rebuilt_topology": s["rebuilt_topology"],
                      "seconds": s["seconds"]})
        print(f"{threads} thread(s), step {k}: {wall:.3f} s (preprocess "
              f"{s['seconds']['preprocess']:.3f} s, topology "
              f"{'rebuilt' if s['rebuilt_topology'] else 'kept'}, rays {s['seconds']['rays']:.3f} s)",
              flush=True)
    return steps


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=60)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--steps", type=int, default=6)
    parser.add_argument("--output", default=os.path.join(benchtools.docs_dir(), "time-series"))
    args = parser.parse_args()
    if args.steps < 2 or args.n < 2:
        parser.error("--steps and --n must be at least 2")
    base = meray.data.rt_analytic(args.n)
    lo, hi = base.GetPointData().GetScalars().GetRange()
    prop = meray.transfer_property([(lo, (0.1, 0.2, 0.9)), (hi * 1.3, (0.9, 0.4, 0.1))],
                                   [(lo, 0.0), (hi * 1.3, 1.0)], 5.0)
    camera = meray.fit_camera(base.GetBounds(), 30.0, 20.0)
    cells = base.GetNumberOfCells()
    runs = {t: measure(base, args, t, prop, camera) for t in (1, 2)}
    command = ("PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 "
               "scripts/time_series_benchmark.py " + " ".join(sys.argv[1:]))
    doc = {"command": command.strip(), "commit": benchtools.git_commit(benchtools.docs_dir()),
           "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
           "machine": benchtools.machine_description(), "cells": cells, "size": args.size,
           "runs": runs}
    with open(args.output + ".json", "w") as f:
        json.dump(doc, f, indent=1)
    lines = [
        "# A time series on one mesh: the cost of each step",
        "",
        f"Regenerate: `{doc['command']}` (commit `{doc['commit']}`, {doc['date']}).",
        "",
        f"rt_analytic n = {args.n} ({cells:,} tetrahedra), {args.size}², a fixed camera; every "
        "step is a new grid (deep copies of the mesh's arrays, as a reader's next time step "
        "gives) with new point scalars. Step 0 is a first frame (topology built); the later "
        "steps keep the topology because their cells' fingerprints match "
        "(`vtkMERayInputTracker`), so a step costs the fingerprints, the new scalars and the "
        "rays. Wall seconds of `RenderToImage`, one run; medians over the later steps.",
        "",
        "| threads | step 0 (first frame) | topology build in it | later step, median | "
        "its preprocessing | its rays | topology rebuilt in later steps |",
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for t, steps in runs.items():
        later = steps[1:]
        med = lambda f: statistics.median(f(s) for s in later)  # noqa: E731
        lines.append(
            f"| {t} | {steps[0]['wall']:.3f} s | {steps[0]['seconds']['topology']:.3f} s | "
            f"{med(lambda s: s['wall']):.3f} s | {med(lambda s: s['seconds']['preprocess']):.3f} s | "
            f"{med(lambda s: s['seconds']['rays']):.3f} s | "
            f"{sum(s['rebuilt_topology'] for s in later)} of {len(later)} |")
    lines += ["", f"Machine: {doc['machine'].get('cpu_model', '')}, {doc['machine'].get('cores', '')} cores".rstrip(), ""]
    with open(args.output + ".md", "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {args.output}.md, .json")


if __name__ == "__main__":
    main()
