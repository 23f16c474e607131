#!/usr/bin/python3
"""How fast the topology (use-sets, face neighbours, boundary faces, packed neighbours) is built
from a grid, as the mapper's first frame builds it: seconds, tetrahedra per second, the build's
peak bytes per tetrahedron, and the stages' shares, on 1 and 2 threads.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 scripts/topology_benchmark.py
        [--n 60 160 272] [--repeats 3] [--output docs/topology-build]

--n are rt_analytic's sizes (5 n^3 tetrahedra: 60 gives 1.08 M, 160 20.5 M, 272 100.6 M). The
stages are timed by the build's progress (UnstructuredMesh::Build reports 0.05 after the cell
check, 0.1 after the point ids, 0.25 after the use-sets, 0.9 after the neighbour search).
Writes OUTPUT.md and OUTPUT.json.
"""
import argparse
import gc
import json
import os
import statistics
import sys
import time

import meray
from meray import benchtools
from vtkmodules.vtkCommonCore import vtkCommand

STAGES = (("cells and ids", 0.1), ("use-sets", 0.25), ("neighbours", 0.9),
          ("checks, boundary, packing", 1.0))


def build_once(grid, threads):
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    mapper.SetNumberOfThreads(threads)
    marks = []
    mapper.AddObserver(vtkCommand.ProgressEvent,
                       lambda o, e: marks.append((time.perf_counter(), o.GetProgress())))
    start = time.perf_counter()
    if not mapper.ComputeMeshStatistics([0] * 5):
        sys.exit(f"topology_benchmark.py: {mapper.GetLastErrorMessage()}")
    build = mapper.GetLastTopologySeconds()
    # Stage ends: the first progress mark at or past each fraction (the cell conversion runs
    # before the build's own 0).
    ends, previous = {}, start
    for name, fraction in STAGES:
        t = next((t for t, p in marks if p >= fraction - 1e-9), marks[-1][0] if marks else start)
        ends[name] = t - previous
        previous = t
    return {"seconds": build, "cells_seconds": mapper.GetLastCellConversionSeconds(),
            "peak_bytes": mapper.GetPeakTopologyBytes(), "stages": ends}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=[60, 160, 272])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--output", default=os.path.join(benchtools.docs_dir(), "topology-build"))
    args = parser.parse_args()
    rows = []
    for n in args.n:
        t0 = time.perf_counter()
        grid = meray.data.rt_analytic(n)
        cells = grid.GetNumberOfCells()
        print(f"n = {n}: {cells:,} tetrahedra generated in {time.perf_counter() - t0:.1f} s",
              flush=True)
        for threads in (1, 2):
            runs = []
            for _ in range(args.repeats):
                runs.append(build_once(grid, threads))
                gc.collect()
                print(f"  {threads} thread(s): {runs[-1]['seconds']:.2f} s", flush=True)
            med = statistics.median(r["seconds"] for r in runs)
            rows.append({"n": n, "cells": cells, "threads": threads, "runs": runs,
                         "median_seconds": med, "tets_per_second": cells / med,
                         "peak_bytes_per_tet": runs[-1]["peak_bytes"] / cells,
                         "stages": {k: statistics.median(r["stages"][k] for r in runs)
                                    for k, _ in STAGES}})
        del grid
        gc.collect()
    command = ("PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 "
               "scripts/topology_benchmark.py " + " ".join(sys.argv[1:])).strip()
    doc = {"command": command, "commit": benchtools.git_commit(benchtools.docs_dir()),
           "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
           "machine": benchtools.machine_description(), "rows": rows}
    with open(args.output + ".json", "w") as f:
        json.dump(doc, f, indent=1)
    m = doc["machine"]
    lines = ["# The topology build: tetrahedra per second and peak memory", "",
             f"Regenerate: `{command}` (commit `{doc['commit']}`, {doc['date']}; "
             f"{m.get('cpu_model', '')}, {m.get('cores', '')} cores, the machine shared). "
             f"Medians of {args.repeats} builds of rt_analytic meshes, each by a new mapper "
             "(`ComputeMeshStatistics`, what a first frame builds); the peak is "
             "`GetPeakTopologyBytes()`, beyond the grid's own arrays.", "",
             "| tetrahedra | threads | build, median (min–max) | M tets/s | peak B/tet | "
             + " | ".join(name for name, _ in STAGES) + " |",
             "| ---: | ---: | ---: | ---: | ---: | " + " | ".join("---:" for _ in STAGES) + " |"]
    for r in rows:
        secs = [x["seconds"] for x in r["runs"]]
        lines.append(f"| {r['cells']:,} | {r['threads']} | {r['median_seconds']:.2f} s "
                     f"({min(secs):.2f}–{max(secs):.2f}) | {r['tets_per_second'] / 1e6:.1f} | "
                     f"{r['peak_bytes_per_tet']:.1f} | "
                     + " | ".join(f"{r['stages'][name]:.2f} s" for name, _ in STAGES) + " |")
    lines.append("")
    with open(args.output + ".md", "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {args.output}.md, .json")


if __name__ == "__main__":
    main()
