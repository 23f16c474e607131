"""ME-Ray against ParaView's own unstructured volume mappers inside ParaView 5.11, serial and
over MPI ranks, on the tetrahedralised Wavelet (Plugin/Testing/Python/paraview_scene.py).

  PYTHONPATH=build/lib/python3/dist-packages:build/lib /usr/bin/python3 scripts/paraview_benchmark.py
      [--extent 10] [--size 256] [--ranks 1 2] [--mappers ME-Ray "Bunyk ray cast" ...] [--frames 3]
      [--frames-for "Z sweep=1"] [--out docs/paraview-accuracy]

Every image is compared with the serial ME-Ray image of the Reference integrator (adaptive
quadrature, the exact one) and each parallel image with its own serial image. Writes
OUT.json (all numbers, the command, the machine and its load), OUT.md (the table; its first
line is the command), OUT.png (the images and the parallel errors; with more than one --ranks)
and OUT-times.png (time per frame and error against Reference, per mapper). --extent 10 is the 40,000-tet wavelet,
--extent 30 the 1.08 M-tet benchmark mesh. Times are whole-frame wall-clock times in pvbatch
on rank 0: the first frame on its own (pipeline update, redistribution over the ranks, render,
compositing), then the median of --frames later still renders of the same view (--frames-for
gives a slow mapper fewer). They are only as good as the machine is idle.
"""
import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from meray import benchtools
from meray.render import read_png

ROOT = Path(__file__).resolve().parents[1]

SCENE = ROOT / "Plugin" / "Testing" / "Python" / "paraview_scene.py"
PARAVIEW_MAPPERS = ["Projected tetra", "Z sweep", "Bunyk ray cast", "Resample To Image"]


def pvbatch(out, mapper, ranks, args, extra=(), frames=None):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    np_args = ["--np", str(ranks)] if ranks > 1 else []
    if frames is None:
        frames = args.frames_for.get(mapper, args.frames)
    command = [str(ROOT / "bin" / "meray"), "pvbatch", *np_args, str(SCENE), "--out", str(out),
               "--mapper", mapper, "--extent", str(args.extent), "--size", str(args.size),
               str(args.size), "--frames", str(frames), *extra]
    start = time.perf_counter()
    result = subprocess.run(command, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if result.returncode != 0:
        print(result.stderr[-2000:], file=sys.stderr)
        raise SystemExit(f"pvbatch failed: {' '.join(command)}")
    record = json.loads(Path(f"{out}.json").read_text())
    record["pvbatch_wall_seconds"] = wall
    return read_png(f"{out}.png")[..., :3].astype(np.float64), record


def errors(image, reference):
    diff = np.abs(image - reference).max(axis=2)
    return {"max": float(diff.max()), "mean": float(diff.mean()),
            "pixels_over_10": int((diff > 10).sum()), "pixels_over_50": int((diff > 50).sum())}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--extent", type=int, default=10)
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--mappers", nargs="+", default=["ME-Ray"] + PARAVIEW_MAPPERS[:3])
    parser.add_argument("--frames", type=int, default=3, help="later frames timed per run")
    parser.add_argument("--frames-for", action="append", default=[], metavar="MAPPER=N",
                        help="fewer later frames for a slow mapper, e.g. 'Z sweep=1'")
    # Not docs/paraview: that is the write-up that cites this study.
    parser.add_argument("--out", default=str(ROOT / "docs" / "paraview-accuracy"))
    parser.add_argument("--work", default=str(ROOT / "build" / "paraview-benchmark"),
                        help="where the pvbatch images and records go")
    args = parser.parse_args()
    args.frames_for = {k: int(v) for k, v in (item.rsplit("=", 1) for item in args.frames_for)}
    out = Path(args.out)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)

    load_before = os.getloadavg()
    # Only the image counts here: no later frames.
    reference, _ = pvbatch(work / "reference", "ME-Ray", 1, args,
                           ["--set", "MERayIntegrator=Reference"], frames=0)
    runs, images = [], {}
    for mapper in args.mappers:
        for ranks in args.ranks:
            tag = f"{mapper.replace(' ', '_')}-np{ranks}"
            image, record = pvbatch(work / tag, mapper, ranks, args)
            images[(mapper, ranks)] = image
            entry = {
                "mapper": mapper,
                "ranks": record["ranks"],
                "first_frame_seconds": record["first_frame_seconds"],
                "later_frame_seconds": statistics.median(record["later_frame_seconds"])
                if record["later_frame_seconds"] else None,
                "later_frames_seconds": record["later_frame_seconds"],
                "pvbatch_wall_seconds": record["pvbatch_wall_seconds"],
                "vs_reference": errors(image, reference),
            }
            if ranks != args.ranks[0] and (mapper, args.ranks[0]) in images:
                entry["vs_serial"] = errors(image, images[(mapper, args.ranks[0])])
            runs.append(entry)
            print(json.dumps(entry), flush=True)

    cells = 5 * (2 * args.extent) ** 3
    result = {
        "command": "PYTHONPATH=build/lib/python3/dist-packages:build/lib "
                   + shlex.join([sys.executable, *sys.argv]),
        "scene": f"Wavelet -{args.extent}..{args.extent} tetrahedralised ({cells} tets), {args.size}^2, "
                 "oblique camera (azimuth 30, elevation 20), 2-point colour and opacity ramps",
        "machine": benchtools.machine_and_load(load_before),
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
        "runs": runs,
    }
    out.with_suffix(".json").write_text(json.dumps(result, indent=1))
    write_table(result, out.with_suffix(".md"))
    if len(args.ranks) > 1:
        plot(args, images, reference, out.with_suffix(".png"))
    plot_times(result, out.parent / (out.name + "-times.png"))
    print("wrote", out.with_suffix(".json"), out.with_suffix(".md"), "and the plots")


def write_table(result, path):
    lines = [f"`{result['command']}`", "", f"{result['scene']}. {result['machine']}.", "",
             "| mapper | ranks | first frame s | later frame s (median) | later frames | "
             "max vs Reference | mean | pixels > 10 | pixels > 50 |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for run in result["runs"]:
        e = run["vs_reference"]
        later = run["later_frame_seconds"]
        lines.append(
            f"| {run['mapper']} | {run['ranks']} | {run['first_frame_seconds']:.2f} | "
            f"{'–' if later is None else f'{later:.2f}'} | {len(run['later_frames_seconds'])} | "
            f"{e['max']:.0f} | {e['mean']:.2f} | {e['pixels_over_10']} | {e['pixels_over_50']} |")
    path.write_text("\n".join(lines) + "\n")


def plot_times(result, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = result["runs"]
    labels = [f"{r['mapper']}\n{r['ranks']} rank{'s' if r['ranks'] > 1 else ''}" for r in runs]
    x = np.arange(len(runs))
    fig, (left, right) = plt.subplots(1, 2, figsize=(max(8, 1.3 * len(runs) + 3), 4))
    later = [r["later_frame_seconds"] or 0.0 for r in runs]
    left.bar(x - 0.2, [r["first_frame_seconds"] for r in runs], 0.4, label="first frame")
    left.bar(x + 0.2, later, 0.4, label="later frame (median)")
    left.set_yscale("log")
    left.set_ylabel("seconds per frame (rank 0, pvbatch)")
    left.legend(fontsize=8)
    right.bar(x - 0.2, [r["vs_reference"]["max"] for r in runs], 0.4, label="max")
    right.bar(x + 0.2, [r["vs_reference"]["mean"] for r in runs], 0.4, label="mean")
    right.set_yscale("symlog", linthresh=1.0)
    right.set_ylabel("error against ME-Ray Reference (8-bit units)")
    right.legend(fontsize=8)
    for ax in (left, right):
        ax.set_xticks(x)
        ax.set_xticklabels(labels, fontsize=7)
    fig.suptitle(result["scene"].split(" tets)")[0] + " tets); " + result["machine"], fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def plot(args, images, reference, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    serial, parallel = args.ranks[0], args.ranks[-1]
    mappers = [m for m in args.mappers if (m, parallel) in images]
    fig, axes = plt.subplots(len(mappers), 3, figsize=(9, 3 * len(mappers)), squeeze=False)
    for row, mapper in enumerate(mappers):
        a, b = images[(mapper, serial)], images[(mapper, parallel)]
        diff = np.abs(b - a).max(axis=2)
        panels = [(a, f"{mapper}, {serial} rank"), (b, f"{mapper}, {parallel} ranks"),
                  (diff, f"|{parallel} ranks - serial|: max {diff.max():.0f}/255")]
        for col, (img, title) in enumerate(panels):
            ax = axes[row][col]
            if img.ndim == 3:
                ax.imshow(img.astype(np.uint8))
            else:
                ax.imshow(img, cmap="magma", vmin=0, vmax=max(16.0, float(img.max())))
            ax.set_title(title, fontsize=9)
            ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=80)


if __name__ == "__main__":
    main()
