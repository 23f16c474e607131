"""Per-rank time and memory of ME-Ray inside ParaView 5.11 over MPI ranks, and where each rank's
frame time goes: ParaView's redistribution for ordered compositing, meray's render (its
preprocessing, setup and rays), IceT's compositing.

  /usr/bin/python3 scripts/paraview_ranks.py [--extent 30] [--size 1024] [--ranks 2]
      [--frames 3] [--memory-limit 12] [--out docs/paraview-ranks]

Runs Plugin/Testing/Python/paraview_scene.py --timer-log under bin/meray pvbatch --np N: the
tetrahedralised Wavelet -E..E (--extent 30: the 1.08 M-tet benchmark mesh, 80: 20.48 M tets),
shown as Volume with ME-Ray. pvbatch's own frame time is rank 0's only, so the scene gathers
ParaView's timer log of every rank after each phase (vtkPVTimerInformation): the view update
and the still render; inside it the render passes ("OpenGL Dev Render") and IceT's
ICET_RENDER_TIME (the local render), ICET_COMPOSITE_TIME and ICET_COLLECT_TIME; the plugin's
mapper adds "ME-Ray preprocess/setup/rays/render" and each rank's cell count, ray count and
peak resident memory (getrusage). The still render's time outside its render passes is
ParaView's redistribution of the grid over the ranks (vtkPVRenderViewDataDeliveryManager's
k-d tree and vtkOrderedCompositeDistributor) and the data delivery.

Writes OUT.json (every rank's parsed and raw numbers, the command, the machine's load),
OUT.md (the tables; the first line is the command) and OUT.png (each rank's frame split into
phases). --memory-limit stops the run when the pvbatch processes together hold more (GiB).
"""
import argparse
import json
import os
import re
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "Plugin" / "Testing" / "Python" / "paraview_scene.py"
# The /proc and machine figures come from the meray package of the build whose plugin pvbatch
# loads (MERAY_BUILD_DIR, as bin/meray); appended, so that a PYTHONPATH naming one still wins.
_BUILD = Path(os.environ.get("MERAY_BUILD_DIR", "build"))
sys.path.append(str((_BUILD if _BUILD.is_absolute() else ROOT / _BUILD)
                    / "lib" / "python3" / "dist-packages"))
from meray import benchtools  # noqa: E402

# "NAME,  SECONDS seconds" with an optional " (inserted time)"; other lines are marks.
TIMED = re.compile(r"^(?P<indent> *)(?P<name>.*?),\s+(?P<seconds>[-+0-9.eE]+) seconds")
# vtkPVMERayVolumeMapper's event; the ray spacing ("1 px apart") came later and is optional here.
RANK_MARK = re.compile(
    r"ME-Ray rank: (\d+) cells, (\d+) rays, (?:[0-9.]+ px apart, )?peak memory (-?\d+) KiB")

# The phases of a rank's frame, in the order they happen; "seconds" sums them to the frame.
PHASES = [
    ("update", "view update"),
    ("redistribution", "redistribution + delivery"),
    ("meray_preprocess", "meray preprocess"),
    ("meray_setup", "meray setup"),
    ("meray_rays", "meray rays"),
    ("meray_texture", "meray image to screen"),
    ("other_render", "other local render"),
    ("composite", "IceT composite"),
    ("collect", "IceT collect"),
    ("other", "other"),
]


def parse_log(lines):
    """Sums of the timer-log entries of one phase on one rank."""
    sums, mark = {}, None
    for line in lines:
        match = TIMED.match(line)
        if not match:
            found = RANK_MARK.search(line)
            if found:
                mark = [int(v) for v in found.groups()]
            continue
        depth = len(match["indent"]) // 4
        key = (depth, match["name"].strip())
        sums[key] = sums.get(key, 0.0) + float(match["seconds"])

    def top(name):
        return sums.get((0, name), 0.0)

    def anywhere(name):
        return sum(v for (depth, n), v in sums.items() if n == name)

    still = top("Still Render")
    passes = sums.get((1, "OpenGL Dev Render"), 0.0)
    local = anywhere("ICET_RENDER_TIME")
    meray = anywhere("ME-Ray render")
    parts = {
        "update": top("RenderView::Update"),
        "redistribution": max(0.0, still - passes),
        "meray_preprocess": anywhere("ME-Ray preprocess"),
        "meray_setup": anywhere("ME-Ray setup"),
        "meray_rays": anywhere("ME-Ray rays"),
        "composite": anywhere("ICET_COMPOSITE_TIME"),
        "collect": anywhere("ICET_COLLECT_TIME"),
    }
    parts["meray_texture"] = max(
        0.0, meray - parts["meray_preprocess"] - parts["meray_setup"] - parts["meray_rays"])
    parts["other_render"] = max(0.0, local - meray)
    parts["other"] = max(0.0, passes - local - parts["composite"] - parts["collect"])
    parts["seconds"] = parts["update"] + still
    parts["top_level"] = sum(v for (depth, _), v in sums.items() if depth == 0)
    parts["still_render"] = still
    parts["meray_render"] = meray
    parts["icet_render"] = local
    if mark:
        parts["cells"], parts["rays"], parts["peak_kib"] = mark
    return parts


def median_parts(frames):
    keys = frames[0].keys()
    return {k: statistics.median(f[k] for f in frames) for k in keys}


def run_scene(args, ranks, out):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    command = [str(ROOT / "bin" / "meray"), "pvbatch", "--np", str(ranks), str(SCENE),
               "--out", str(out), "--mapper", "ME-Ray", "--extent", str(args.extent),
               "--size", str(args.size), str(args.size), "--frames", str(args.frames),
               "--timer-log"]
    print(shlex.join(command), flush=True)
    start = time.perf_counter()
    process = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    peak = 0
    while process.poll() is None:
        peak = max(peak, benchtools.tree_rss(process.pid))
        if peak > args.memory_limit * benchtools.GIB:
            process.kill()
            raise SystemExit(f"stopped: the pvbatch processes held {peak / benchtools.GIB:.1f} GiB "
                             f"(--memory-limit {args.memory_limit})")
        time.sleep(1.0)
    stdout, stderr = process.communicate()
    wall = time.perf_counter() - start
    if process.returncode != 0:
        print(stdout[-2000:], stderr[-4000:], file=sys.stderr)
        raise SystemExit(f"pvbatch failed: {shlex.join(command)}")
    record = json.loads(Path(f"{out}.json").read_text())
    return record, wall, peak


def summarise(record):
    logs = record["timer_logs"]
    ranks = sorted(logs["first"], key=int)
    per_rank = []
    for rank in ranks:
        first = parse_log(logs["first"][rank])
        later = [parse_log(frame[rank]) for frame in logs["later"]]
        pipeline = parse_log(logs["pipeline"][rank])
        last = later[-1] if later else first
        per_rank.append({
            "rank": int(rank),
            "cells": last.get("cells"),
            "rays": last.get("rays"),
            "peak_mib": last["peak_kib"] / 1024 if last.get("peak_kib", -1) >= 0 else None,
            "resident_mib_at_end": record["memory_kib"].get(rank, 0) / 1024,
            "pipeline_seconds": pipeline["top_level"],
            "first_frame": first,
            "later_frames": later,
            "later_median": median_parts(later) if later else None,
        })
    return per_rank


def fraction_row(label, rank, parts):
    total = parts["seconds"] or 1.0
    cells = [f"{100 * parts[key] / total:.0f} %" for key, _ in PHASES]
    return f"| {label} | {rank} | {parts['seconds']:.2f} | " + " | ".join(cells) + " |"


def write_report(result, path):
    lines = [f"`{result['command']}`", "",
             f"{result['scene']}. {result['machine']}.", ""]
    for run in result["runs"]:
        lines += [f"### {run['ranks']} ranks", "",
                  f"pvbatch wall time {run['pvbatch_wall_seconds']:.0f} s; rank 0's first frame "
                  f"{run['first_frame_seconds']:.2f} s, later frames (median) "
                  f"{statistics.median(run['later_frame_seconds']):.2f} s (pvbatch's own timing); "
                  f"all pvbatch processes together at most {run['watched_peak_mib'] / 1024:.2f} GiB "
                  "resident.", "",
                  "| rank | cells | rays | peak resident MiB | resident at end MiB | source + Show s | first frame s "
                  "| later frame s (median) | meray setup s | meray rays s | IceT composite + collect s |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for r in run["per_rank"]:
            m = r["later_median"]
            peak = f"{r['peak_mib']:.0f}" if r["peak_mib"] is not None else "–"
            lines.append(
                f"| {r['rank']} | {r['cells']} | {r['rays']} | {peak} | "
                f"{r['resident_mib_at_end']:.0f} | {r['pipeline_seconds']:.2f} | {r['first_frame']['seconds']:.2f} | "
                f"{m['seconds']:.2f} | {m['meray_setup']:.3f} | {m['meray_rays']:.2f} | "
                f"{m['composite'] + m['collect']:.3f} |")
        lines += ["", "Where each rank's frame goes (share of that rank's frame time):", "",
                  "| frame | rank | seconds | " + " | ".join(label for _, label in PHASES) + " |",
                  "| --- | --- | --- | " + " | ".join("---" for _ in PHASES) + " |"]
        for r in run["per_rank"]:
            lines.append(fraction_row("first", r["rank"], r["first_frame"]))
        for r in run["per_rank"]:
            lines.append(fraction_row("later (median)", r["rank"], r["later_median"]))
        lines.append("")
    path.write_text("\n".join(lines))


def plot(result, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bars = []
    for run in result["runs"]:
        for frame, key in (("first", "first_frame"), ("later", "later_median")):
            for r in run["per_rank"]:
                bars.append((f"{run['ranks']} ranks, rank {r['rank']}, {frame}", r[key]))
    fig, ax = plt.subplots(figsize=(11, 0.45 * len(bars) + 2.0))
    colours = plt.get_cmap("tab10").colors
    for row, (label, parts) in enumerate(bars):
        left = 0.0
        for i, (key, name) in enumerate(PHASES):
            ax.barh(row, parts[key], left=left, color=colours[i % 10],
                    label=name if row == 0 else None)
            left += parts[key]
    ax.set_yticks(range(len(bars)))
    ax.set_yticklabels([label for label, _ in bars], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("seconds (each rank's own timer log)")
    ax.set_title(result["scene"].split(" tets)")[0] + f" tets), {result['size']}²; "
                 + result["machine"], fontsize=8)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--extent", type=int, default=30)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--ranks", type=int, nargs="+", default=[2])
    parser.add_argument("--frames", type=int, default=3, help="later frames per run (median)")
    parser.add_argument("--memory-limit", type=float, default=12.0,
                        help="GiB for all pvbatch processes together")
    parser.add_argument("--out", default=str(ROOT / "docs" / "paraview-ranks"))
    parser.add_argument("--work", default=str(ROOT / "build" / "paraview-ranks"))
    args = parser.parse_args()
    out, work = Path(args.out), Path(args.work)
    work.mkdir(parents=True, exist_ok=True)

    load_before = os.getloadavg()
    runs = []
    for ranks in args.ranks:
        record, wall, peak = run_scene(args, ranks, work / f"ME-Ray-e{args.extent}-np{ranks}")
        runs.append({
            "ranks": ranks,
            "pvbatch_wall_seconds": wall,
            "watched_peak_mib": peak / 2**20,
            "first_frame_seconds": record["first_frame_seconds"],
            "later_frame_seconds": record["later_frame_seconds"],
            "per_rank": summarise(record),
            "timer_logs": record["timer_logs"],
        })
    cells = 5 * (2 * args.extent) ** 3
    result = {
        "command": shlex.join([sys.executable, *sys.argv]),
        "scene": f"Wavelet -{args.extent}..{args.extent} tetrahedralised ({cells:,} tets), "
                 f"{args.size}², ME-Ray with its defaults (EME, pre-integrated, all threads)",
        "size": args.size,
        "machine": benchtools.machine_and_load(load_before),
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
        "runs": runs,
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(result, indent=1))
    write_report(result, out.with_suffix(".md"))
    plot(result, out.with_suffix(".png"))
    print("wrote", out.with_suffix(".json"), out.with_suffix(".md"), out.with_suffix(".png"))


if __name__ == "__main__":
    main()
