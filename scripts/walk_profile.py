#!/usr/bin/python3
"""Where the ray walk's instructions go: a callgrind profile of one frame, by part of the walk.

This machine has no hardware performance counters, so the profile is valgrind's: callgrind
counts every instruction of one later frame (the `meray bench` rt scene, dense transfer
function, after a first frame and a 2-degree azimuth step, 1 thread) with its simulated cache
(data reads and writes, last-level misses). valgrind runs no AVX-512, so the walk profiled (and
timed beside it) is the four-lane AVX2 one. The vectorised kernel is one function, RunLanesOf in
Filters/Core/VectorKernel.h: its instructions are attributed by source line, each line to the
section it lies in, the sections being delimited by the marker comments of KERNEL_MARKERS
(found in the current source at run time: edit the table, not line numbers, when the kernel
changes). An instruction inlined from another function counts for the kernel line that called it (the
outermost frame of `addr2line -i`). The scalar code the kernel calls back into (integration,
the exact step, the ME face cache, escaped neighbours) and the code around the lanes (tile
entries, the scalar walk of a ray's start and hand-backs, the lane refill) are attributed by
function (CALLEE_PARTS), with everything they call. Each part is divided by the frame's cell
steps. The simulated caches are warmed by the frame before the counted one. A separate run of
the same frame without valgrind gives the time, and from it an estimate of the cycles per step
(wall x threads x clock / steps, and the same from the CPU time: no counters, estimates).

The profiled library is built in build-profile/ (Release flags plus -g: the same code as the
Release build, with line tables). Writes docs/performance/walk-profile.{md,json}.

    /usr/bin/python3 scripts/walk_profile.py [--n 30 60] [--size 256] [--modes EME ME]
"""

import argparse
import bisect
import collections
import datetime
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The kernel: its demangled name, its source file, the line that opens its definition.
KERNEL_FUNCTION = r"\bRunLanesOf<"
KERNEL_SOURCE = "Filters/Core/VectorKernel.h"
KERNEL_DEFINITION = r"^\S.*\bvoid RunLanesOf\s*\("
# Marker regexes (on a source line inside the kernel) -> part. A section runs from its marker
# to the next marker found; lines before the first marker (entry, constants, the loop's first
# load) are KERNEL_HEAD_PART. Optional markers may be missing from the source.
KERNEL_MARKERS = [
    (r"^\s*// Integrat", "integration", True),
    (r"^\s*// Step\(w, ok\)", "neighbour visibility", False),
    (r"^\s*// The next cell", "next cell (points, apex)", False),
    (r"^\s*// The three sides", "side tests", False),
    (r"^\s*// Exit k where", "exit (face, point)", False),
    (r"^\s*// TetraExitPoint", "exit (face, point)", False),
    (r"^\s*if \(faceCache\)", "face cache (ME)", True),
    (r"^\s*t1 = StdMin\(StdMax\(t1, t0\)", "exit (face, point)", True),
    (r"^\s*// The decided lanes' exits", "exit (face, point)", False),
    (r"^\s*const int exactBits = ", "fallback: exact step", True),
    (r"^\s*// The entry of the next cell", "neighbour, next entry", False),
    (r"^\s*// Run's loop head", "loop (head, stop tests)", False),
]
KERNEL_HEAD_PART = "loop (head, stop tests)"
# The line counting the kernel's loop iterations (its execution count: four lane slots each).
KERNEL_ITERATION_LINE = r"\+\+iterations\b"
# Functions (demangled-name regexes, first match wins) -> part, with all they call. The kernel
# is split by line instead; HOST_FUNCTIONS are the lane loop around it.
CALLEE_PARTS = [
    (r"LaneCalls<[^>]*>::Integrate\b", "integration"),
    (r"LaneCalls<[^>]*>::Step\b", "fallback: exact step"),
    (r"LaneCalls<[^>]*>::ExitDepth\b", "face cache (ME)"),
    (r"LaneCalls<[^>]*>::Escaped\b", "neighbour, next entry"),
    (r"\bCollectTileEntries<|\bEntryTest\b", "tile entries"),
    (r"\bRayWalker<", "scalar walk (ray starts, hand-backs)"),
]
HOST_FUNCTIONS = r"\bRenderTileVector<|\bRenderTile<|\bRunLanes\("
HOST_PART = "lane overhead (refill, hand-back)"
OUTSIDE_PART = "frame outside the tiles"
# The order of the table's rows.
PART_ORDER = [
    "side tests", "exit (face, point)", "next cell (points, apex)", "neighbour, next entry",
    "neighbour visibility", "integration", "loop (head, stop tests)", "face cache (ME)",
    "fallback: exact step", HOST_PART, "scalar walk (ray starts, hand-backs)", "tile entries",
]
# Parts whose instructions are also broken down by the (inlined) function they come from.
DETAIL_PARTS = ("integration", "fallback: exact step", "face cache (ME)")
DETAIL_MINOR = 0.02  # functions below this share of their part are summed as "(other)"
# The record's vector_hand_backs (meray.frame_statistics), in the order the report lists them.
HAND_BACKS = ("left_cells", "lost", "opaque", "budget", "entry_ahead", "depth_limit")

CONTROL_SOURCE = r"""
#include <valgrind/callgrind.h>
void meray_profile_start(void) { CALLGRIND_START_INSTRUMENTATION; }
void meray_profile_zero(void) { CALLGRIND_ZERO_STATS; }
void meray_profile_stop(void) { CALLGRIND_DUMP_STATS_AT("frame"); CALLGRIND_STOP_INSTRUMENTATION; }
"""


def fail(message):
    sys.exit(f"walk_profile.py: {message}")


def run(command, **kw):
    result = subprocess.run(command, capture_output=True, text=True, **kw)
    if result.returncode != 0:
        tail = "\n".join((result.stdout + result.stderr).splitlines()[-30:])
        fail(f"{' '.join(command[:3])} ... failed ({result.returncode}):\n{tail}")
    return result


# --------------------------------------------------------------------------------------------
# Worker: one frame, in its own process (under valgrind or timed)
# --------------------------------------------------------------------------------------------

def worker(args):
    import ctypes

    import meray
    from meray import bench
    from meray.options import MODES
    from vtkmodules.vtkCommonCore import vtkFloatArray
    from vtkmodules.vtkRenderingCore import vtkRenderer, vtkVolume

    control = ctypes.CDLL(args.control) if args.control else None
    grid = meray.data.rt_analytic(args.n[0])
    bounds = grid.GetBounds()
    prop, _ = bench.scene_property(meray, grid, "dense")
    camera = meray.fit_camera(bounds, azimuth=bench.CAMERA_AZIMUTH,
                              elevation=bench.CAMERA_ELEVATION, view_angle=bench.VIEW_ANGLE)
    ren = vtkRenderer()  # only to reset the camera's clipping range
    ren.SetActiveCamera(camera)
    rgba = vtkFloatArray()
    rgba.SetNumberOfComponents(4)
    rgba.SetNumberOfTuples(args.size * args.size)
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetMode(MODES[args.worker])
    mapper.SetNumberOfThreads(1)
    mapper.WideVectorsOff()  # valgrind has no AVX-512: the timed run walks the same kernel
    mapper.SetRayOffset(bench.RAY_OFFSET)
    mapper.SetMaximumOpacity(bench.MAXIMUM_OPACITY)
    mapper.CountMissingRaysOff()
    mapper.SetInputData(grid)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    def render():
        t, c = time.perf_counter(), time.process_time()
        if not mapper.RenderToImage(volume, camera, args.size, args.size, rgba):
            raise RuntimeError(mapper.GetLastErrorMessage())
        return time.perf_counter() - t, time.process_time() - c

    def turn(degrees):
        camera.Azimuth(degrees)
        camera.OrthogonalizeViewUp()
        ren.ResetCameraClippingRange(bounds)

    render()  # the first frame: topology, tables, face cache built
    out = {"cells": grid.GetNumberOfCells()}
    if control:
        # The simulated caches start empty: the first view again warms them (as the frame
        # before it would), and only then the counts start.
        control.meray_profile_start()
        render()
        turn(bench.LATER_AZIMUTH_STEP)
        control.meray_profile_zero()
        render()
        control.meray_profile_stop()
    else:
        turn(bench.LATER_AZIMUTH_STEP)
        frames = []
        for _ in range(args.repeats):
            turn(-bench.LATER_AZIMUTH_STEP)  # the views alternate: every frame is a new view
            render()
            turn(bench.LATER_AZIMUTH_STEP)
            wall, cpu = render()
            stats = meray.frame_statistics(mapper)
            frames.append({"wall": wall, "cpu": cpu, "rays": stats["seconds"]["rays"],
                           "steps": stats["steps"]})
        out["frames"] = frames
        out["loadavg"] = os.getloadavg()[0]
    stats = meray.frame_statistics(mapper)
    out.update(stats, hand_backs=stats["vector_hand_backs"])
    with open(args.out, "w") as f:
        json.dump(out, f)


# --------------------------------------------------------------------------------------------
# The callgrind output (written with --compress-pos=no --compress-strings=no)
# --------------------------------------------------------------------------------------------

class Profile:
    """Self costs per (object, function, address) and calls per (object, function)."""

    def __init__(self, path):
        self.events = []
        self.self_costs = collections.defaultdict(lambda: collections.defaultdict(list))
        self.calls = collections.defaultdict(list)  # caller -> [(address, callee, costs)]
        self.totals = None
        self.desc = []
        ob = fn = cob = cfn = None
        pending_call = False
        with open(path) as f:
            for line in f:
                c = line[0]
                if c in "0123456789":
                    fields = line.split()
                    address = int(fields[0], 16)
                    costs = [int(v) for v in fields[2:]]
                    if pending_call:
                        self.calls[(ob, fn)].append((address, (cob or ob, cfn), costs))
                        pending_call = False
                        cob = None
                    else:
                        add(self.self_costs[(ob, fn)][address], costs)
                elif line.startswith("fn="):
                    fn = line[3:].rstrip("\n")
                elif line.startswith("ob="):
                    ob = line[3:].rstrip("\n")
                elif line.startswith("cob="):
                    cob = line[4:].rstrip("\n")
                elif line.startswith("cfn="):
                    cfn = line[4:].rstrip("\n")
                elif line.startswith("calls="):
                    pending_call = True
                elif line.startswith("events:"):
                    self.events = line.split()[1:]
                elif line.startswith("positions:"):
                    if line.split()[1:] != ["instr", "line"]:
                        fail(f"unexpected callgrind positions: {line.strip()}")
                elif line.startswith(("summary:", "totals:")):
                    self.totals = [int(v) for v in line.split()[1:]]
                elif line.startswith("desc:"):
                    self.desc.append(line[5:].strip())
        self.inclusive = collections.defaultdict(list)  # callee -> summed call costs
        for edges in self.calls.values():
            for _, callee, costs in edges:
                add(self.inclusive[callee], costs)

    def self_total(self, key):
        total = []
        for costs in self.self_costs.get(key, {}).values():
            add(total, costs)
        return total


def add(total, costs, scale=1.0):
    if len(total) < len(costs):
        total.extend([0] * (len(costs) - len(total)))
    for i, v in enumerate(costs):
        total[i] += v * scale


# --------------------------------------------------------------------------------------------
# Attribution
# --------------------------------------------------------------------------------------------

def kernel_sections(source_path):
    """(first line, last line, [(line, part)]) of the kernel in the current source."""
    with open(source_path) as f:
        lines = f.read().splitlines()
    start = next((i + 1 for i, s in enumerate(lines) if re.search(KERNEL_DEFINITION, s)), None)
    if start is None:
        fail(f"no line matching {KERNEL_DEFINITION!r} in {source_path}")
    end = next((i + 1 for i in range(start, len(lines)) if lines[i].startswith("}")), len(lines))
    markers = []
    for regex, part, optional in KERNEL_MARKERS:
        found = [n for n in range(start, end + 1) if re.search(regex, lines[n - 1])]
        if not found and not optional:
            fail(f"no kernel marker {regex!r} in {source_path}:{start}-{end}: update KERNEL_MARKERS")
        markers += [(n, part) for n in found]
    iteration = [n for n in range(start, end + 1) if re.search(KERNEL_ITERATION_LINE, lines[n - 1])]
    return start, end, sorted(markers), iteration


# Inlined frames that count for the function they were inlined into (the detail's names).
LIBRARY_FRAME = r"^(std::|__gnu_cxx::|_mm|__)"


def outermost_lines(lib, addresses, source_name):
    """address -> (line in source_name of the outermost inline frame, innermost function that
    is not a library frame) from addr2line -i."""
    if not addresses:
        return {}
    text = run(["addr2line", "-a", "-i", "-f", "-C", "-e", lib],
               input="\n".join(f"{a:#x}" for a in addresses) + "\n").stdout.splitlines()
    result, current, frames = {}, None, []

    def close():
        if current is not None:
            line = None
            for function, location in reversed(frames):  # the outermost frame first
                path, _, number = location.rpartition(":")
                number = number.split()[0] if number else ""
                if path.endswith(source_name) and number.isdigit():
                    line = int(number)
                    break
            own = [f for f, _ in frames if not re.match(LIBRARY_FRAME, f)]
            result[current] = (line, own[0] if own else (frames[0][0] if frames else ""))

    i = 0
    while i < len(text):
        if text[i].startswith("0x"):
            close()
            current, frames = int(text[i], 16), []
            i += 1
        else:
            frames.append((text[i], text[i + 1] if i + 1 < len(text) else "??:0"))
            i += 2
    close()
    return result


def instruction_classes(lib, base_addresses):
    """file offset -> instruction class, from objdump -d of the given addresses' functions."""
    out = run(["objdump", "-d", "--no-show-raw-insn", "-M", "intel", lib]).stdout
    classes = {}
    wanted = set(base_addresses)
    for line in out.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\s+(\S+)\s*(.*)", line)
        if not m:
            continue
        address = int(m.group(1), 16)
        if address in wanted:
            classes[address] = classify(m.group(2), m.group(3))
    return classes


FP_OP = re.compile(r"^v?(add|sub|mul|div|max|min|sqrt|fmadd\d*|fmsub\d*|fnmadd\d*|fnmsub\d*|"
                   r"hadd|cmp[a-z]*|round|andn?|or|xor|blendv?)(p|s)([ds])$")


def classify(mnemonic, operands):
    """('gather' | 'fp' | 'branch' | 'other', double-precision operations)."""
    if "gather" in mnemonic:
        return "gather", 0
    m = FP_OP.match(mnemonic)
    if m and m.group(1) not in ("and", "andn", "or", "xor", "blend", "blendv"):
        width = 1 if m.group(2) == "s" else (4 if "ymm" in operands else 2)
        if m.group(3) == "s":
            width *= 2 if m.group(2) == "p" else 1  # float lanes count as operations too
        fused = 2 if "fm" in m.group(1) or "fnm" in m.group(1) else 1
        return "fp", width * fused
    if mnemonic.startswith("j") or mnemonic.startswith("call") or mnemonic.startswith("ret"):
        return "branch", 0
    return "other", 0


def attribute(profile, source_path):
    """Part -> summed costs (and the instruction mix) of the frame's tiles; the kernel's loop
    iterations (from its iteration line's execution count)."""
    start, end, markers, iteration_lines = kernel_sections(source_path)
    marker_lines = [n for n, _ in markers]
    kernels = [k for k in profile.self_costs if re.search(KERNEL_FUNCTION, k[1] or "")]
    kernels += [k for k in profile.inclusive if re.search(KERNEL_FUNCTION, k[1] or "")
                and k not in kernels]
    if not kernels:
        fail("no RunLanes in the profile: did the frame run the vectorised walk?")
    # Callgrind writes a shared object's addresses relative to where it was loaded: the
    # addresses of its file, as addr2line and objdump read them.
    line_of, mix_of = {}, {}

    def mix_for(ob):
        if ob not in mix_of:
            addresses = {a for k in profile.self_costs if k[0] == ob for a in profile.self_costs[k]}
            mix_of[ob] = instruction_classes(ob, addresses) if ob and os.path.isfile(ob) else {}
        return mix_of[ob]

    for key in kernels:
        ob = key[0]
        addresses = sorted(set(profile.self_costs.get(key, {}))
                           | {a for a, _, _ in profile.calls.get(key, [])})
        lines = outermost_lines(ob, addresses, os.path.basename(KERNEL_SOURCE))
        line_of[key] = {a: lines.get(a, (None, ""))[0] for a in addresses}

    def section(line):
        if line is None or not start <= line <= end:
            return KERNEL_HEAD_PART
        i = bisect.bisect_right(marker_lines, line) - 1
        return markers[i][1] if i >= 0 else KERNEL_HEAD_PART

    parts = collections.defaultdict(list)
    mix = collections.defaultdict(lambda: collections.defaultdict(float))
    detail = collections.defaultdict(lambda: collections.defaultdict(float))
    iterations = [0]

    def add_self(key, address, costs, part, scale, inlined=True):
        add(parts[part], costs, scale)
        ob = key[0]
        kind, ops = mix_for(ob).get(address, ("other", 0))
        mix[part][kind] += costs[0] * scale
        mix[part]["dp_ops"] += costs[0] * ops * scale
        if part in DETAIL_PARTS:
            detail[part][(ob, key[1], address if inlined else None)] += costs[0] * scale

    def callee_part(callee):
        name = callee[1] or ""
        for regex, part in CALLEE_PARTS:
            if re.search(regex, name):
                return part
        return None

    def descend(key, scale, part, stack):
        """Everything `key` costs (scaled to the calls that reached it) into `part`, except
        what the kernel splits by line and what CALLEE_PARTS names."""
        is_kernel = key in kernels
        for address, costs in profile.self_costs.get(key, {}).items():
            where = section(line_of[key][address]) if is_kernel else part
            add_self(key, address, costs, where, scale, not is_kernel)
            if is_kernel and line_of[key][address] in iteration_lines:
                iterations[0] = max(iterations[0], costs[0] * scale)
        for address, callee, costs in profile.calls.get(key, []):
            here = section(line_of[key][address]) if is_kernel else part
            named = callee_part(callee)
            target = named or here
            if callee in stack or not profile.inclusive.get(callee, [0])[0]:
                add(parts[target], costs, scale)
                continue
            share = scale * costs[0] / profile.inclusive[callee][0]
            descend(callee, share, target, stack | {callee})

    tiles = []
    for caller, edges in profile.calls.items():
        if re.search(HOST_FUNCTIONS, caller[1] or ""):
            continue
        for _, callee, costs in edges:
            if re.search(HOST_FUNCTIONS, callee[1] or ""):
                add(tiles, costs)
                descend(callee, costs[0] / profile.inclusive[callee][0], HOST_PART, {callee})
    if not tiles:
        fail("no tile rendering in the profile")
    outside = [t - v for t, v in zip(profile.totals, tiles)]
    return parts, mix, function_detail(detail), tiles, outside, iterations[0]


def short_name(function):
    """meray::detail::Foo<Bar>::Baz(int) const -> Foo::Baz."""
    name = function.replace("(anonymous namespace)::", "")
    while re.search(r"<[^<>]*>", name):
        name = re.sub(r"<[^<>]*>", "", name)
    name = name.split("(")[0].split()[-1] if name.split("(")[0].split() else name
    parts = [p for p in name.split("::") if p not in ("meray", "detail")] or [name]
    return "::".join(parts[-2:])


def function_detail(detail):
    """part -> {innermost (inlined) function: instructions} of DETAIL_PARTS."""
    out = {}
    for part, costs in detail.items():
        names = collections.defaultdict(float)
        by_object = collections.defaultdict(set)
        for ob, _, address in costs:
            if address is not None:
                by_object[ob].add(address)
        inner = {}
        for ob, addresses in by_object.items():
            if ob and os.path.isfile(ob) and "meray" in os.path.basename(ob):
                found = outermost_lines(ob, sorted(addresses), os.path.basename(KERNEL_SOURCE))
                inner.update({(ob, a): f for a, (_, f) in found.items()})
        for (ob, fn, address), ir in costs.items():
            names[short_name(inner.get((ob, address)) or fn or "?")] += ir
        total = sum(names.values())
        minor = sum(v for v in names.values() if v < DETAIL_MINOR * total)
        names = {k: v for k, v in names.items() if v >= DETAIL_MINOR * total}
        if minor:
            names["(other)"] = minor
        out[part] = dict(sorted(names.items(), key=lambda kv: -kv[1]))
    return out


# --------------------------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------------------------

def build(build_dir):
    if not os.path.isfile(os.path.join(build_dir, "build.ninja")):
        run(["cmake", "-S", ROOT, "-B", build_dir, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
             "-DCMAKE_CXX_FLAGS_RELEASE=-O3 -DNDEBUG -g", "-DCMAKE_C_FLAGS_RELEASE=-O3 -DNDEBUG -g",
             "-DPython3_EXECUTABLE=/usr/bin/python3", "-DBUILD_TESTING=OFF"])
    run(["cmake", "--build", build_dir])
    control = os.path.join(build_dir, "walk-profile", "callgrind_frame.so")
    os.makedirs(os.path.dirname(control), exist_ok=True)
    source = control[:-3] + ".c"
    with open(source, "w") as f:
        f.write(CONTROL_SOURCE)
    run(["cc", "-O1", "-shared", "-fPIC", "-o", control, source])
    return control


def cache_options():
    """--I1/--D1/--LL of this machine's caches (sysfs): valgrind's own detection took this
    AMD EPYC's last level for 256 MiB, direct-mapped."""
    folder = "/sys/devices/system/cpu/cpu0/cache"
    found = {}  # option -> (level, "size,ways,line")
    for index in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
        def read(name):
            with open(os.path.join(folder, index, name)) as f:
                return f.read().strip()
        try:
            level, kind = int(read("level")), read("type")
            size = int(read("size").rstrip("K")) * 1024
            value = f"{size},{read('ways_of_associativity')},{read('coherency_line_size')}"
        except (OSError, ValueError):
            continue
        option = {"Instruction": "--I1", "Data": "--D1"}.get(kind) if level == 1 else "--LL"
        if option and level >= found.get(option, (0, ""))[0]:
            found[option] = (level, value)
    return [f"{k}={v}" for k, (_, v) in sorted(found.items())] if len(found) == 3 else []


COPY_SOURCE = r"""
import json, time
import numpy as np
a = np.ones(2**25); b = np.empty_like(a)
times = []
for _ in range(5):
    t = time.process_time(); np.copyto(b, a); times.append(time.process_time() - t)
print(json.dumps(2 * a.nbytes / min(times) / 1e9))
"""
# Twelve independent chains of 4-lane FMAs: enough to keep both FMA pipes busy.
PEAK_SOURCE = r"""
#include <immintrin.h>
#include <stdio.h>
#include <time.h>
int main(void)
{
  const long n = 50000000;
  double best = 1e30, sink = 0.0;
  for (int r = 0; r < 3; ++r)
  {
    __m256d a[12];
    const __m256d m = _mm256_set1_pd(0.9999999), c = _mm256_set1_pd(1e-9);
    for (int i = 0; i < 12; ++i)
      a[i] = _mm256_set1_pd(i);
    struct timespec t0, t1;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
    for (long k = 0; k < n; ++k)
      for (int i = 0; i < 12; ++i)
        a[i] = _mm256_fmadd_pd(a[i], m, c);
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
    const double s = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    best = s < best ? s : best;
    for (int i = 0; i < 12; ++i)
      sink += a[i][0];
  }
  printf("%.6g %.3g\n", n * 12.0 * 8.0 / best / 1e9, sink);
  return 0;
}
"""


def machine_limits(build_dir):
    """One core's memory copy bandwidth (read + write of 256 MiB arrays, NumPy) and its peak
    double-precision rate (independent 4-lane FMAs): what the walk is set against."""
    folder = os.path.join(build_dir, "walk-profile")
    source, binary = os.path.join(folder, "peak.c"), os.path.join(folder, "peak")
    with open(source, "w") as f:
        f.write(PEAK_SOURCE)
    run(["cc", "-O2", "-mavx2", "-mfma", "-o", binary, source])
    peak = float(run([binary]).stdout.split()[0])
    copy = json.loads(run([sys.executable, "-c", COPY_SOURCE]).stdout)
    return {"copy_gb_s": copy, "peak_gflop_s": peak}


def cpu_mhz():
    """The clock /proc/cpuinfo gives, in MHz, or None."""
    from meray import benchtools

    mhz = benchtools.cpu_info().get("cpu_mhz")
    return float(mhz) if mhz else None


def profile_mode(mode, n, args, env, control, work):
    name = f"{mode}-n{n}"
    stats_path = os.path.join(work, f"{name}-stats.json")
    out_file = os.path.join(work, f"callgrind.{name}.out")
    command = ["valgrind", "--tool=callgrind", "--instr-atstart=no", "--dump-instr=yes",
               "--compress-pos=no", "--compress-strings=no", f"--callgrind-out-file={out_file}"]
    if not args.no_cache_sim:
        command += ["--cache-sim=yes"] + cache_options()
    command += [sys.executable, os.path.abspath(__file__), "--worker", mode, "--n", str(n),
                "--size", str(args.size), "--control", control, "--out", stats_path]
    t = time.perf_counter()
    run(command, env=env)
    seconds = time.perf_counter() - t
    dumps = sorted(p for p in os.listdir(work) if p.startswith(f"callgrind.{name}.out."))
    if not dumps:
        fail(f"callgrind wrote no frame dump for {name}")
    with open(stats_path) as f:
        stats = json.load(f)
    if stats["walk"] != "avx2":
        fail(f"{name}: the frame ran the {stats['walk']} walk under valgrind "
             f"({stats['scalar_walk_reason']})")
    profile = Profile(os.path.join(work, dumps[0]))
    if args.keep:
        os.makedirs(args.keep, exist_ok=True)
        shutil.copy(os.path.join(work, dumps[0]), os.path.join(args.keep, f"callgrind.{name}.out"))
    parts, mix, detail, tiles, outside, iterations = attribute(
        profile, os.path.join(ROOT, KERNEL_SOURCE))
    timed_path = os.path.join(work, f"{name}-timed.json")
    run([sys.executable, os.path.abspath(__file__), "--worker", mode, "--n", str(n),
         "--size", str(args.size), "--repeats", str(args.repeats), "--out", timed_path], env=env)
    with open(timed_path) as f:
        timed = json.load(f)
    return summarise(mode, n, profile, stats, timed, parts, mix, detail, tiles, outside, iterations,
                     seconds)


def summarise(mode, n, profile, stats, timed, parts, mix, detail, tiles, outside, iterations,
              seconds):
    ev = {name: i for i, name in enumerate(profile.events)}
    steps = stats["steps"]

    def per_step(costs, name):
        if name not in ev:
            return None
        return costs[ev[name]] / steps if len(costs) > ev[name] else 0.0

    rows = []
    for part in PART_ORDER + sorted(set(parts) - set(PART_ORDER)):
        if part not in parts:
            continue
        costs = parts[part]
        row = {"part": part, "instructions": per_step(costs, "Ir"),
               "share": costs[0] / tiles[0],
               "dp_ops": mix[part]["dp_ops"] / steps,
               "gathers": mix[part]["gather"] / steps}
        for name in ("Dr", "Dw", "D1mr", "D1mw", "DLmr", "DLmw"):
            row[name] = per_step(costs, name)
        rows.append(row)
    line = 64
    for d in profile.desc:
        m = re.match(r"LL cache:\s+\d+ B, (\d+) B", d)
        if m:
            line = int(m.group(1))
    mhz = cpu_mhz()
    frames = timed["frames"]
    # The fastest frame: the least disturbed by the other load on the machine.
    ray_seconds = min(f["rays"] for f in frames)
    wall = min(f["wall"] for f in frames)
    ray_median = statistics.median(f["rays"] for f in frames)
    # The rays' share of the frame's CPU time (the process' own: time another process held
    # the core is left out; one thread per core here, so no sibling shares it).
    ray_cpu = min(f["cpu"] * f["rays"] / f["wall"] for f in frames)
    timed_steps = frames[0]["steps"]

    def totals(costs):
        out = {"instructions": per_step(costs, "Ir")}
        for name in ("Dr", "Dw", "D1mr", "D1mw", "DLmr", "DLmw"):
            out[name] = per_step(costs, name)
        return out

    tile_totals = totals(tiles)
    ll = (tile_totals.get("DLmr") or 0.0) + (tile_totals.get("DLmw") or 0.0)
    cycles = ray_seconds * 1 * mhz * 1e6 / timed_steps if mhz else None
    return {
        "mode": mode, "n": n, "cells": stats["cells"], "steps": steps, "rays": stats["rays"],
        "entries": stats["entries"], "visible_cells": stats["visible_cells"],
        "lost_rays": stats["lost_rays"], "predicates": stats["predicates"],
        "exact_predicates": stats["exact_predicates"], "vector_steps": stats["vector_steps"],
        "vector_exact_steps": stats["vector_exact_steps"], "vector_lanes": stats["vector_lanes"],
        "hand_backs": stats["hand_backs"], "kernel_iterations": iterations,
        "detail": {part: {name: ir / steps for name, ir in names.items()}
                   for part, names in detail.items()},
        "rows": rows, "tiles": tile_totals, "outside": totals(outside),
        "frame": totals(profile.totals),
        "tile_dp_ops": sum(mix[p]["dp_ops"] for p in mix) / steps,
        "tile_gathers": sum(mix[p]["gather"] for p in mix) / steps,
        "ll_bytes_per_step": ll * line, "ll_bytes_per_frame": ll * line * steps,
        "cache_desc": [d for d in profile.desc if "cache" in d],
        "timed": {"ray_seconds": ray_seconds, "frame_seconds": wall, "steps": timed_steps,
                  "ray_seconds_median": ray_median, "ray_cpu_seconds": ray_cpu,
                  "cpu_cycles_per_step": ray_cpu * mhz * 1e6 / timed_steps if mhz else None,
                  "cycles_per_step_median": ray_median * mhz * 1e6 / timed_steps if mhz else None,
                  "repeats": len(frames), "loadavg": timed["loadavg"],
                  "cycles_per_step": cycles,
                  "frame_cycles_per_step": wall * mhz * 1e6 / timed_steps if mhz else None},
        "valgrind_seconds": seconds,
    }


def fmt(v, digits=1):
    return "" if v is None else f"{v:,.{digits}f}"


def write_report(doc, md_path):
    limits, modes = doc["limits"], doc["modes"]
    heads = [f"{m['mode']}, {m['cells'] / 1e6:.2f} M tets" for m in modes]

    def table(rows):
        out = ["| | " + " | ".join(heads) + " |", "| --- |" + " ---: |" * len(heads)]
        return out + [f"| {name} | " + " | ".join(values) + " |" for name, values in rows]

    def both(m, key):
        return (m["tiles"][key[0]] or 0) + (m["tiles"][key[1]] or 0)

    parts = [p for p in PART_ORDER if any(p in {r["part"] for r in m["rows"]} for m in modes)]
    parts += sorted({r["part"] for m in modes for r in m["rows"]} - set(parts))
    part_rows = []
    for part in parts:
        cells = []
        for m in modes:
            r = next((r for r in m["rows"] if r["part"] == part), None)
            cells.append(f"{r['instructions']:.1f} ({r['share']:.1%})" if r else "")
        part_rows.append((part, cells))
    part_rows.append(("**tiles (the walk)**",
                      [f"**{m['tiles']['instructions']:.1f}**" for m in modes]))
    part_rows.append((OUTSIDE_PART, [f"{m['outside']['instructions']:.1f}" for m in modes]))

    def walk(m, f):
        return f(m, m["timed"])

    def ms_share(seconds, m):
        return f"{seconds * 1e3:.2f} ms ({seconds / m['timed']['ray_cpu_seconds']:.1%})"

    steps_in_scalar = lambda m: m["steps"] - m["vector_steps"] - m["vector_exact_steps"]
    # --no-cache-sim: callgrind counted instructions only, so no data or cache rows.
    cached = all(m["tiles"].get("Dr") is not None for m in modes)
    cache_rows = [
        ("data reads / writes per step",
         [f"{m['tiles']['Dr']:.1f} / {m['tiles']['Dw']:.1f}" for m in modes]),
        ("D1 misses / step", [f"{both(m, ('D1mr', 'D1mw')):.2f}" for m in modes]),
        ("LL misses / step", [f"{both(m, ('DLmr', 'DLmw')):.3f}" for m in modes]),
        ("LL traffic a frame", [f"{m['ll_bytes_per_frame'] / 1e6:.1f} MB" for m in modes]),
    ] if cached else []
    machine_rows = [
        ("double-precision operations / step", [f"{m['tile_dp_ops']:.1f}" for m in modes]),
        ("gathers / step", [f"{m['tile_gathers']:.2f}" for m in modes]),
    ] + cache_rows + [
        ("lane slots that stepped",
         [f"{m['vector_steps'] / max(1, 4 * m['kernel_iterations']):.1%}" for m in modes]),
        ("ray time, fastest of the timed frames",
         [walk(m, lambda m, t: f"{t['ray_seconds'] * 1e3:.1f} ms") for m in modes]),
        ("cycles / step from the ray time",
         [walk(m, lambda m, t: f"{t['cycles_per_step']:.0f} ({t['cycles_per_step_median']:.0f})")
          for m in modes]),
        ("**cycles / step from the CPU time (estimate)**",
         [walk(m, lambda m, t: f"**{t['cpu_cycles_per_step']:.0f}**") for m in modes]),
        ("instructions / cycle (estimate, CPU time)",
         [walk(m, lambda m, t: f"{m['tiles']['instructions'] / t['cpu_cycles_per_step']:.2f}")
          for m in modes]),
        ("the arithmetic at peak rate (share of the rays' CPU time)",
         [ms_share(m["tile_dp_ops"] * m["steps"] / limits["peak_gflop_s"] / 1e9, m)
          for m in modes]),
    ] + ([
        ("the LL traffic at copy bandwidth (share)",
         [ms_share(m["ll_bytes_per_frame"] / limits["copy_gb_s"] / 1e9, m) for m in modes]),
    ] if cached else [])
    fallback_rows = [
        ("cell steps", [f"{m['steps']:,}" for m in modes]),
        ("decided in lanes", [f"{m['vector_steps']:,}" for m in modes]),
        ("exact steps for lanes (filter uncertain)",
         [f"{m['vector_exact_steps']:,} ({m['vector_exact_steps'] / m['steps']:.2%})"
          for m in modes]),
        ("steps in the scalar walk", [f"{steps_in_scalar(m):,}" for m in modes]),
        ("rays / lane loads", [f"{m['rays']:,} / {m['vector_lanes']:,}" for m in modes]),
    ]
    for reason in HAND_BACKS:
        fallback_rows.append((f"hand-backs: {reason.replace('_', ' ')}",
                              [f"{m['hand_backs'][reason]:,}" for m in modes]))
    lines = [
        "# Walk profile: instructions per cell step, by part",
        "",
        f"Regenerate: `{doc['command']}` (commit `{doc['commit']}`, {doc['date']}, "
        f"{doc['seconds'] / 60:.1f} min). {doc['valgrind']} (callgrind with simulated caches, "
        f"this CPU's sizes from sysfs) on {doc['cpu']} at {doc['mhz']:.0f} MHz "
        "(/proc/cpuinfo). This machine has no hardware performance counters: instructions and "
        "cache misses are valgrind's, cycles an estimate from a separate timed run.",
        "",
        f"Scene: `meray bench`'s rt scene, {doc['size']}², dense transfer function, one later "
        "frame (a 2-degree azimuth step after a first frame), 1 thread, missing-ray count off; "
        "built in `build-profile/` (the Release flags plus `-g`). Per step: divided by the "
        f"frame's cell steps. The kernel (`RunLanesOf`, `{KERNEL_SOURCE}`, four lanes: valgrind "
        "runs no AVX-512) is split by source "
        "line at the marker comments listed in the script's `KERNEL_MARKERS` (an inlined function "
        "counts for the kernel line that calls it; the compiler moves a few instructions across "
        "sections); the callbacks and the code around the lanes by function, with all they "
        "call.",
        "",
        "## Instructions per cell step (share of the walk)",
        "",
    ] + table(part_rows) + [
        "",
        "## Against the machine's limits",
        "",
        f"One core copies {limits['copy_gb_s']:.1f} GB/s (NumPy, 256 MiB arrays) and peaks at "
        f"{limits['peak_gflop_s']:.1f} GFLOP/s (independent 4-lane FMAs), both timed in this run "
        "(CPU time). Operations count a 4-lane instruction 4 times and an FMA twice (adds, "
        "multiplies, divides, square roots, minima and maxima, compares). Cycles per step = "
        "ray time x 1 thread x clock / steps, from the fastest of "
        f"{modes[0]['timed']['repeats']} timed frames (the median's in parentheses), and the "
        "same from the frame's CPU time scaled by the rays' share of its wall time: the machine "
        "is shared, and the CPU time leaves out the time other processes held the core. "
        "Estimates both: no counters.",
        "",
    ] + table(machine_rows) + [
        "",
        "## Fallbacks: why lanes hand their rays back",
        "",
    ] + table(fallback_rows)
    for part, names in modes[-1]["detail"].items():
        if sum(names.values()) >= 1.0:
            lines += ["", f"{part[0].upper() + part[1:]} by (inlined) function, instructions per "
                      f"step ({heads[-1]}): " + ", ".join(f"{k} {v:.1f}" for k, v in names.items())
                      + "."]
    lines += ["", "Each configuration's per-part data reads, writes and misses: the .json beside "
              "this file.", ""]
    with open(md_path, "w") as f:
        f.write("\n".join(lines))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, nargs="+", default=[30, 60],
                        help="rt scene cells per axis (5 n^3 tets); several: one profile each")
    parser.add_argument("--size", type=int, default=256, help="image width and height")
    parser.add_argument("--modes", nargs="+", default=["EME", "ME"], choices=["EME", "ME"])
    parser.add_argument("--repeats", type=int, default=9, help="timed frames (the fastest counts)")
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build-profile"))
    parser.add_argument("--output", default=os.path.join(ROOT, "docs", "performance",
                                                         "walk-profile"),
                        help="report path without .md/.json")
    parser.add_argument("--no-cache-sim", action="store_true", help="instructions only (faster)")
    parser.add_argument("--keep", help="folder to copy the callgrind outputs to")
    parser.add_argument("--worker", choices=["EME", "ME"], help=argparse.SUPPRESS)
    parser.add_argument("--control", help=argparse.SUPPRESS)
    parser.add_argument("--out", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args)
        return
    for tool in ("valgrind", "addr2line", "objdump", "cc", "cmake"):
        if shutil.which(tool) is None:
            fail(f"{tool} not found (apt-get install valgrind binutils gcc cmake)")
    start = time.perf_counter()
    control = build(args.build_dir)
    site = os.path.join(args.build_dir, "lib", "python3", "dist-packages")
    env = dict(os.environ, PYTHONPATH=site, OMP_NUM_THREADS="1")
    # The machine and commit figures (cpu_mhz too): the profiled build's own meray package.
    sys.path.insert(0, site)
    from meray import benchtools

    valgrind_version = run(["valgrind", "--version"]).stdout.strip()
    results = []
    limits = machine_limits(args.build_dir)
    with tempfile.TemporaryDirectory(prefix="walk-profile-") as work:
        for n in args.n:
            for mode in args.modes:
                print(f"walk_profile.py: {mode}, n = {n}, under callgrind ...", flush=True)
                results.append(profile_mode(mode, n, args, env, control, work))
    argv = [a for a in sys.argv[1:] if a]
    doc = {
        "command": " ".join(["/usr/bin/python3", "scripts/walk_profile.py"] + argv),
        "commit": benchtools.git_commit(ROOT),
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "valgrind": valgrind_version, "cpu": benchtools.cpu_info().get("cpu_model", ""),
        "mhz": cpu_mhz(),
        "size": args.size, "limits": limits, "modes": results,
        "seconds": time.perf_counter() - start,
    }
    os.makedirs(os.path.dirname(args.output), exist_ok=True)
    with open(args.output + ".json", "w") as f:
        json.dump(doc, f, indent=1)
    write_report(doc, args.output + ".md")
    with open(args.output + ".md") as f:
        print(f.read())


if __name__ == "__main__":
    main()
