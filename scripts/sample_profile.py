#!/usr/bin/python3
"""Where the later frames' time goes, on the walk this CPU runs: a sampled profile.

This machine has no hardware performance counters and valgrind runs no AVX-512, so
walk_profile.py counts the instructions of the four-lane kernel. This profiles the walk that
runs here (eight lanes where the CPU has AVX-512): a small sampler, compiled here and loaded into
the worker, takes the worker's program counter on a profiling timer (setitimer's ITIMER_PROF,
asked for every millisecond of CPU time; the kernel's scheduler tick, 4 ms on Debian's, limits
it: the report gives the rate measured) while it renders later frames of `meray bench`'s rt
scene (dense transfer
function, the bench's camera, a 2-degree azimuth step a frame). Each sample is attributed to the
function of libmerayFilters it fell in (nm), or to the library it fell in elsewhere; in the
functions with the most samples, to the instruction (objdump). A sample lands on the
instruction after one that stalls as often as on the stalling one: read the hottest
instructions as places, not causes. Writes docs/performance/sample-profile.{md,json}.

    /usr/bin/python3 scripts/sample_profile.py [--n 60] [--size 1024] [--mode EME] [--threads 1]
        [--frames 30] [--walk auto]
"""

import argparse
import bisect
import collections
import datetime
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIBRARY = "libmerayFilters.so"
HOT_FUNCTIONS = 1  # functions whose instructions are listed (the kernel, on this scene)
HOT_INSTRUCTIONS = 16
MINOR = 0.005  # functions below this share of the samples are summed as "(other)"

SAMPLER_SOURCE = r"""
#define _GNU_SOURCE
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/time.h>
#include <ucontext.h>
#define CAPACITY 8000000
static unsigned long samples[CAPACITY];
static volatile long count;
static void take(int sig, siginfo_t* info, void* context)
{
  (void)sig;
  (void)info;
  long i = __sync_fetch_and_add(&count, 1);
  if (i < CAPACITY)
    samples[i] = (unsigned long)((ucontext_t*)context)->uc_mcontext.gregs[REG_RIP];
}
int sampler_start(long microseconds)
{
  struct sigaction action;
  memset(&action, 0, sizeof action);
  action.sa_sigaction = take;
  action.sa_flags = SA_SIGINFO | SA_RESTART;
  if (sigaction(SIGPROF, &action, 0) != 0)
    return -1;
  struct itimerval every = { { 0, microseconds }, { 0, microseconds } };
  return setitimer(ITIMER_PROF, &every, 0);
}
int sampler_stop(const char* samplesPath, const char* mapsPath)
{
  struct itimerval off;
  memset(&off, 0, sizeof off);
  setitimer(ITIMER_PROF, &off, 0);
  FILE* out = fopen(samplesPath, "w");
  if (!out)
    return -1;
  long n = count < CAPACITY ? count : CAPACITY;
  for (long i = 0; i < n; ++i)
    fprintf(out, "%lx\n", samples[i]);
  fclose(out);
  FILE* maps = fopen("/proc/self/maps", "r");
  FILE* copy = fopen(mapsPath, "w");
  if (!maps || !copy)
    return -1;
  char line[4096];
  while (fgets(line, sizeof line, maps))
    fputs(line, copy);
  fclose(maps);
  fclose(copy);
  return (int)(n > 0x7fffffff ? 0x7fffffff : n);
}
"""


def fail(message):
    sys.exit(f"sample_profile.py: {message}")


def run(command, **kw):
    try:
        result = subprocess.run(command, capture_output=True, text=True, **kw)
    except OSError as e:
        fail(f"cannot run {command[0]}: {e.strerror}")
    if result.returncode != 0:
        tail = "\n".join((result.stdout + result.stderr).splitlines()[-30:])
        fail(f"{' '.join(command[:3])} ... failed ({result.returncode}):\n{tail}")
    return result


# --------------------------------------------------------------------------------------------
# Worker: the frames, sampled, in their own process
# --------------------------------------------------------------------------------------------

def worker(args):
    import ctypes

    import meray
    from meray import bench
    from meray.options import MODES, set_walk
    from vtkmodules.vtkCommonCore import vtkFloatArray
    from vtkmodules.vtkRenderingCore import vtkRenderer, vtkVolume

    sampler = ctypes.CDLL(args.sampler)
    sampler.sampler_start.argtypes = [ctypes.c_long]
    sampler.sampler_stop.argtypes = [ctypes.c_char_p, ctypes.c_char_p]
    grid = meray.data.rt_analytic(args.n)
    bounds = grid.GetBounds()
    prop, _ = bench.scene_property(meray, grid, "dense")
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetMode(MODES[args.mode])
    mapper.SetIntegrator(bench.INTEGRATORS["preint"])
    mapper.SetNumberOfThreads(args.threads)
    mapper.SetRayOffset(bench.RAY_OFFSET)
    mapper.SetMaximumOpacity(bench.MAXIMUM_OPACITY)
    set_walk(mapper, args.walk)
    mapper.SetInputData(grid)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    rgba = vtkFloatArray()
    rgba.SetNumberOfComponents(4)
    rgba.SetNumberOfTuples(args.size * args.size)
    frames = []
    for frame in range(args.frames + 1):
        azimuth = bench.CAMERA_AZIMUTH + bench.LATER_AZIMUTH_STEP * (frame % 2)
        camera = meray.fit_camera(bounds, azimuth=azimuth, elevation=bench.CAMERA_ELEVATION,
                                  view_angle=bench.VIEW_ANGLE)
        ren = vtkRenderer()  # only to reset the camera's clipping range
        ren.SetActiveCamera(camera)
        ren.ResetCameraClippingRange(bounds)
        if frame == 1:  # the first frame (the topology build) is not sampled
            if sampler.sampler_start(args.period) != 0:
                fail("setitimer refused the profiling timer")
        cpu = time.process_time()
        if not mapper.RenderToImage(volume, camera, args.size, args.size, rgba):
            fail("RenderToImage failed")
        record = meray.frame_statistics(mapper)
        frames.append({"cpu_seconds": time.process_time() - cpu,
                       "ray_seconds": record["seconds"]["rays"], "steps": record["steps"],
                       "walk": record["walk"], "lost_rays": record["lost_rays"],
                       "missing_rays": record["missing_rays"]})
    taken = sampler.sampler_stop(args.samples.encode(), args.maps.encode())
    if taken < 0:
        fail("could not write the samples")
    print(json.dumps({"frames": frames[1:], "first": frames[0], "samples": taken}))


# --------------------------------------------------------------------------------------------
# Attribution
# --------------------------------------------------------------------------------------------

def load_segments(maps_path):
    """The executable mappings: (start, end, file offset, path)."""
    segments = []
    with open(maps_path) as f:
        for line in f:
            parts = line.split()
            if len(parts) >= 6 and "x" in parts[1] and not line.rstrip().endswith("(deleted)"):
                lo, hi = (int(x, 16) for x in parts[0].split("-"))
                segments.append((lo, hi, int(parts[2], 16), parts[5]))
    segments.sort()
    return segments


def file_to_vaddr(library):
    """A function mapping a file offset of the library's code to its virtual address."""
    loads = []
    for line in run(["readelf", "-lW", library]).stdout.splitlines():
        parts = line.split()
        if parts and parts[0] == "LOAD":
            loads.append((int(parts[1], 16), int(parts[2], 16), int(parts[4], 16)))

    def convert(offset):
        for file_offset, vaddr, size in loads:
            if file_offset <= offset < file_offset + size:
                return offset - file_offset + vaddr
        return offset
    return convert


def symbols(library):
    table = []
    for line in run(["nm", "-C", "--defined-only", "-S", library]).stdout.splitlines():
        parts = line.split(None, 3)
        if len(parts) == 4 and parts[2] in "tTwW":
            table.append((int(parts[0], 16), int(parts[1], 16), parts[3]))
    table.sort()
    return table


def attribute(samples, segments, library):
    """Samples per function of the library (by address) and per other mapping."""
    convert = file_to_vaddr(library)
    table = symbols(library)
    starts = [s[0] for s in table]
    starts_of_segments = [s[0] for s in segments]
    by_function = collections.Counter()
    by_address = collections.Counter()
    for pc in samples:
        i = bisect.bisect_right(starts_of_segments, pc) - 1
        if i < 0 or pc >= segments[i][1]:
            by_function["[unmapped]"] += 1
            continue
        lo, _, offset, path = segments[i]
        if os.path.realpath(path) != os.path.realpath(library):
            by_function[f"[{os.path.basename(path)}]"] += 1
            continue
        address = convert(pc - lo + offset)
        j = bisect.bisect_right(starts, address) - 1
        if j >= 0 and address < table[j][0] + table[j][1]:
            by_function[table[j][2]] += 1
            by_address[address] += 1
        else:
            by_function[f"[{LIBRARY}, no symbol]"] += 1
    return by_function, by_address, table


def hot_instructions(library, table, name, by_address):
    entry = next(s for s in table if s[2] == name)
    start, size = entry[0], entry[1]
    listing = run(["objdump", "-d", "--no-show-raw-insn", f"--start-address={start}",
                   f"--stop-address={start + size}", library]).stdout.splitlines()
    rows = []
    before = ""
    for line in listing:
        m = re.match(r"\s*([0-9a-f]+):\s*(.*)", line)
        if m:
            address = int(m.group(1), 16)
            text = re.sub(r"\s+#.*", "", m.group(2)).strip()
            text = re.sub(r"<[^>]*>", "", text).strip()
            rows.append((address, by_address.get(address, 0), text, before))
            before = text
    total = sum(row[1] for row in rows)
    return total, sorted(rows, key=lambda r: -r[1])[:HOT_INSTRUCTIONS]


def lost_and_missing(frames):
    lost = sum(f["lost_rays"] for f in frames)
    missing = sum(f["missing_rays"] for f in frames)
    if lost == 0 and missing == 0:
        return "no frame lost or missed a ray"
    return f"{lost:,} lost and {missing:,} missing rays over the frames"


def short(name, width=110):
    name = name.replace("meray::detail::", "").replace("(anonymous namespace)::", "")
    return name if len(name) <= width else name[:width - 3] + "..."


# --------------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------------

def write_report(args, result, by_function, hot, out_md, elapsed, command):
    frames = result["frames"]
    total = sum(by_function.values())
    rays = statistics.median(f["ray_seconds"] for f in frames)
    cpu = statistics.median(f["cpu_seconds"] for f in frames)
    steps = frames[-1]["steps"]
    try:
        commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip() or "unknown"
    except OSError:
        commit = "unknown"
    sampled = sum(f["cpu_seconds"] for f in frames)
    cpu_name = "unknown CPU"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu_name = line.split(":", 1)[1].strip()
                break
    lines = [
        "# Sampled profile: where the later frames' time goes, on the walk this CPU runs",
        "",
        f"Regenerate: `{command}` (commit `{commit}`, "
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, "
        f"{elapsed / 60:.1f} min). {cpu_name}, {os.cpu_count()} cores.",
        "",
        f"Scene: `meray bench`'s rt scene, n = {args.n} ({5 * args.n ** 3:,} tets), "
        f"{args.size}², dense transfer function, preint, {args.mode}, {args.threads} "
        f"thread{'s' if args.threads > 1 else ''}, walk `{frames[-1]['walk']}` (`--walk "
        f"{args.walk}`). {len(frames)} later frames sampled (the first frame is not): "
        f"{total:,} samples over {sampled:.1f} s of the frames' CPU time, one every "
        f"{1e3 * sampled / max(total, 1):.1f} ms (the timer was asked for {args.period} µs; "
        f"the kernel's tick rounds it up). Median later frame: rays {rays:.3f} s, CPU "
        f"{cpu:.3f} s, {steps:,} cell steps; {lost_and_missing(frames)}.",
        "",
        "A sample is the program counter when the profiling timer fired, so it lands on the "
        "instruction waiting to retire: after a stall, often the next one. Shares of all the "
        "samples of the worker process (Python and VTK included); names in brackets are "
        "mappings other than meray's library.",
        "",
        "## By function",
        "",
        "| samples | share | function |",
        "| ---: | ---: | --- |",
    ]
    other = 0
    for name, count in by_function.most_common():
        if count / total < MINOR:
            other += count
            continue
        lines.append(f"| {count:,} | {100 * count / total:.1f} % | `{short(name)}` |")
    lines.append(f"| {other:,} | {100 * other / total:.1f} % | (other, each below "
                 f"{100 * MINOR:.1f} %) |")
    for name, (in_function, rows) in hot:
        lines += ["", f"## Hottest instructions of `{short(name, 200)}`", "",
                  f"{in_function:,} samples in the function.", "",
                  "| address | samples | share of the function | instruction | the one before |",
                  "| --- | ---: | ---: | --- | --- |"]
        for address, count, text, before in rows:
            lines.append(f"| {address:x} | {count:,} | {100 * count / max(in_function, 1):.1f} % "
                         f"| `{text}` | `{before}` |")
    lines.append("")
    with open(out_md, "w") as f:
        f.write("\n".join(lines))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=60, help="rt mesh size (5 n^3 tets)")
    parser.add_argument("--size", type=int, default=1024, help="image width and height")
    parser.add_argument("--mode", default="EME", choices=["EME", "ME"])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--frames", type=int, default=30, help="later frames sampled")
    parser.add_argument("--walk", default="auto", choices=["auto", "avx512", "avx2", "scalar"])
    parser.add_argument("--period", type=int, default=1000,
                        help="µs of CPU time a sample (below 1 s; the kernel's tick rounds up)")
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    parser.add_argument("--output", default=os.path.join(ROOT, "docs", "performance",
                                                         "sample-profile"))
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--sampler", help=argparse.SUPPRESS)
    parser.add_argument("--samples", help=argparse.SUPPRESS)
    parser.add_argument("--maps", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.frames < 1 or args.n < 1 or args.size < 1 or args.threads < 1 or args.period < 1:
        fail("--n, --size, --threads, --frames and --period must be positive")
    if args.period >= 1000000:
        fail("--period must be below 1000000 µs")
    if args.worker:
        worker(args)
        return
    library = os.path.join(args.build_dir, "lib", LIBRARY)
    package = os.path.join(args.build_dir, "lib", "python3", "dist-packages")
    if not os.path.exists(library) or not os.path.isdir(package):
        fail(f"no build in {args.build_dir} (run scripts/setup.sh)")
    started = time.time()
    with tempfile.TemporaryDirectory(prefix="meray-sample-") as tmp:
        source = os.path.join(tmp, "sampler.c")
        with open(source, "w") as f:
            f.write(SAMPLER_SOURCE)
        sampler = os.path.join(tmp, "sampler.so")
        run(["gcc", "-O2", "-shared", "-fPIC", "-o", sampler, source])
        samples_path, maps_path = os.path.join(tmp, "samples"), os.path.join(tmp, "maps")
        print(f"sample_profile.py: {args.frames + 1} frames of rt n = {args.n} at {args.size}², "
              f"{args.mode}, {args.threads} thread(s), sampled ...", file=sys.stderr, flush=True)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            p for p in (package, os.environ.get("PYTHONPATH")) if p))
        out = run([sys.executable, os.path.abspath(__file__), "--worker", "--sampler", sampler,
                   "--samples", samples_path, "--maps", maps_path, "--n", str(args.n),
                   "--size", str(args.size), "--mode", args.mode, "--threads", str(args.threads),
                   "--frames", str(args.frames), "--walk", args.walk, "--period",
                   str(args.period)], env=env).stdout
        result = json.loads(out.strip().splitlines()[-1])
        with open(samples_path) as f:
            samples = [int(line, 16) for line in f if line.strip()]
        segments = load_segments(maps_path)
        # The library the worker loaded (the build's, through the package's run path).
        loaded = [s[3] for s in segments if os.path.basename(s[3]).startswith(LIBRARY)]
        if not loaded:
            fail(f"the worker did not load {LIBRARY}")
        library = loaded[0]
        by_function, by_address, table = attribute(samples, segments, library)
    if not samples:
        fail("no samples (the timer never fired)")
    names = [n for n, _ in by_function.most_common() if not n.startswith("[")][:HOT_FUNCTIONS]
    hot = [(name, hot_instructions(library, table, name, by_address)) for name in names]
    command = "/usr/bin/python3 scripts/sample_profile.py" + "".join(
        f" --{k} {v}" for k, v in (("n", args.n), ("size", args.size), ("mode", args.mode),
                                   ("threads", args.threads), ("frames", args.frames),
                                   ("walk", args.walk)) if v != parser.get_default(k))
    os.makedirs(os.path.dirname(args.output), exist_ok=True)
    write_report(args, result, by_function, hot, args.output + ".md", time.time() - started,
                 command)
    with open(args.output + ".json", "w") as f:
        json.dump({"args": {k: v for k, v in vars(args).items() if k not in
                            ("worker", "sampler", "samples", "maps")},
                   "frames": result["frames"], "first": result["first"],
                   "samples": len(samples), "functions": dict(by_function.most_common()),
                   "hot": {name: [{"address": f"{a:x}", "samples": c, "instruction": t,
                                   "before": b} for a, c, t, b in rows]
                           for name, (_, rows) in hot}},
                  f, indent=1)
    print(f"wrote {args.output}.md and .json ({len(samples):,} samples)", file=sys.stderr)


if __name__ == "__main__":
    main()
