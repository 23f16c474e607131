#!/usr/bin/python3
"""What N ranks would need for 100 M and 1 B tetrahedra (memory per rank, time per frame, where
it goes), projected from measured runs of ME-Ray in ParaView on 2 ranks
(docs/paraview-ranks-20M.json and -53M.json, scripts/paraview_ranks.py).

    /usr/bin/python3 scripts/past_one_box.py [--measured A.json B.json] [--output docs/past-one-box]

The model, per rank, from each run's rank with the larger figures:
- memory grows with the rank's cells, at the larger of the runs' peak bytes per cell (which
  include ParaView's copies during its redistribution);
- meray's ray time, and ParaView's redistribution (the first frame's largest part), grow as a
  power of the rank's cells, the exponent fitted through the two runs (same image size);
- meray's preprocessing and setup grow with the rank's cells; compositing is taken as measured
  (IceT's time per frame at that image size).
Each rank is assumed to have one core, as the measured ranks had (2 ranks on 2 cores).
"""
import argparse
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
DOCS = os.path.join(HERE, os.pardir, "docs")


def inputs(path):
    """The per-rank figures of a measured run: its rank with the larger ones."""
    with open(path) as f:
        doc = json.load(f)
    run = doc["runs"][0]
    per = run["per_rank"]

    def later(r, k):
        return sorted(f[k] for f in r["later_frames"])[len(r["later_frames"]) // 2]

    cells = max(r["cells"] for r in per)
    return {
        "doc": doc, "path": path, "ranks": run["ranks"], "cells": cells,
        "total": sum(r["cells"] for r in per),
        "peak_per_cell": max(r["peak_mib"] for r in per) * 2 ** 20 / cells,
        "end_per_cell": max(r["resident_mib_at_end"] for r in per) * 2 ** 20 / cells,
        "rays": max(later(r, "meray_rays") for r in per),
        "meray_other": max(later(r, "meray_preprocess") + later(r, "meray_setup") for r in per),
        "composite": max(later(r, "composite") + later(r, "collect") for r in per),
        "redistribution": max(r["first_frame"]["redistribution"] for r in per),
        "build": max(r["first_frame"]["meray_preprocess"] for r in per),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--measured", nargs=2, default=[
        os.path.join(DOCS, "paraview-ranks-20M.json"), os.path.join(DOCS, "paraview-ranks-53M.json")])
    parser.add_argument("--output", default=os.path.join(DOCS, "past-one-box"))
    args = parser.parse_args()
    small, large = sorted((inputs(p) for p in args.measured), key=lambda m: m["cells"])
    ratio = math.log(large["cells"] / small["cells"])
    rays_exp = math.log(large["rays"] / small["rays"]) / ratio
    redis_exp = math.log(large["redistribution"] / small["redistribution"]) / ratio
    peak_per_cell = max(small["peak_per_cell"], large["peak_per_cell"])
    end_per_cell = max(small["end_per_cell"], large["end_per_cell"])
    base = large
    rows = []
    for tets in (100e6, 1e9):
        for n in (2, 4, 8, 16, 32, 64, 128, 256):
            c = tets / n
            x = c / base["cells"]
            r_time = base["rays"] * x ** rays_exp
            later_frame = r_time + base["meray_other"] * x + base["composite"]
            first = base["redistribution"] * x ** redis_exp + base["build"] * x + later_frame
            rows.append({"tets": tets, "ranks": n, "cells_per_rank": c,
                         "peak_gib": c * peak_per_cell / 2 ** 30,
                         "resident_gib": c * end_per_cell / 2 ** 30,
                         "rays_s": r_time, "later_s": later_frame, "first_s": first})
    name = lambda m: os.path.basename(m["path"]).replace(".json", ".md")  # noqa: E731
    lines = [
        "# Past one box: what N ranks would need (a projection)", "",
        "Regenerate: `/usr/bin/python3 scripts/past_one_box.py`, from "
        f"[{name(small)}]({name(small)}) and [{name(large)}]({name(large)}) (their commands at "
        "their tops). A model, not a measurement: the rules are in the script's docstring; the "
        f"image size is the runs', {base['doc']['size']}².", "",
        "Measured, per rank of the 2-rank runs (2 ranks on 2 shared cores, one box):", "",
        "| run | cells per rank | peak B/cell | B/cell after | meray rays s | preprocess + setup s "
        "| IceT s | redistribution s (first frame) | meray topology s (first frame) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for m in (small, large):
        lines.append(f"| [{name(m)}]({name(m)}) | {m['cells']:,} | {m['peak_per_cell']:.0f} | "
                     f"{m['end_per_cell']:.0f} | {m['rays']:.2f} | {m['meray_other']:.3f} | "
                     f"{m['composite']:.3f} | {m['redistribution']:.1f} | {m['build']:.2f} |")
    lines += [
        "", f"Fitted through the two: ray time ~ (cells per rank)^{rays_exp:.2f}, redistribution "
        f"~ (cells per rank)^{redis_exp:.2f}; memory at {peak_per_cell:.0f} B/cell peak, "
        f"{end_per_cell:.0f} after.", "",
        "| tets | ranks | cells per rank | peak GiB per rank | GiB per rank after | later frame s "
        "(rays) | first frame s | fits one 24 GiB box per rank |",
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {r['tets'] / 1e6:,.0f} M | {r['ranks']} | {r['cells_per_rank'] / 1e6:,.1f} M | "
            f"{r['peak_gib']:.1f} | {r['resident_gib']:.1f} | {r['later_s']:.2f} "
            f"({r['rays_s']:.2f}) | {r['first_s']:.1f} | {'yes' if r['peak_gib'] < 22 else 'no'} |")
    lines += ["",
              "Where the time goes: later frames are meray's rays (the fitted power of each "
              "rank's cells), with compositing constant per frame at this image size; first "
              "frames are ParaView's redistribution of the grid for ordered compositing (its "
              "fitted power: slightly more than linear). The memory is mostly ParaView's (its "
              "copies of the grid while redistributing; meray's own part is the 14 to 53 B/tet of "
              "[first-frame-1M](first-frame-1M/benchmarks.md)). Not modelled: ghost cells growing "
              "with the ranks, network time between boxes (the measured ranks shared memory), "
              "more than one core per rank.", ""]
    with open(args.output + ".md", "w") as f:
        f.write("\n".join(lines))
    with open(args.output + ".json", "w") as f:
        json.dump({"measured": [name(small), name(large)], "rays_exponent": rays_exp,
                   "redistribution_exponent": redis_exp, "rows": rows}, f, indent=1)
    print(f"wrote {args.output}.md, .json")


if __name__ == "__main__":
    main()
