"""What every meray measurement needs, written once for ``meray bench`` and the scripts in
``scripts/``: worker processes under watch, a virtual X display for VTK's windows, the
process' memory and CPU figures from ``/proc``, medians, and a description of the machine and
of the build that was measured.

A worker is a separate process that prints its result as one ``RESULT <json>`` line
(:func:`emit_result`); the driver runs it with :func:`run_worker` and reads that line back
with :func:`last_result`.
"""

import collections
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from . import _paths

RESULT_PREFIX = "RESULT "
# Set in the environment of the re-run under xvfb-run, so that it does not re-run itself again.
XVFB_MARKER = "MERAY_XVFB"
POLL_SECONDS = 1.0
# A watched worker is killed when the machine's available memory drops below this: past it the
# kernel's OOM killer would pick a process, and not necessarily the worker.
MIN_AVAILABLE_BYTES = 0.5 * 2.0**30
GIB = 2.0**30


# --------------------------------------------------------------------------------------------
# /proc figures
# --------------------------------------------------------------------------------------------

def proc_fields(path, keys):
    """The given "Key: N kB" fields of a /proc file (status, meminfo), in bytes."""
    values = {}
    with open(path) as f:
        for line in f:
            key, _, rest = line.partition(":")
            if key in keys:
                values[key] = int(rest.split()[0]) * 1024
    return values


def memory_status():
    """This process' resident set (VmRSS) and its peak (VmHWM), in bytes."""
    return proc_fields("/proc/self/status", ("VmRSS", "VmHWM"))


def meminfo():
    """The machine's MemTotal and MemAvailable, in bytes."""
    return proc_fields("/proc/meminfo", ("MemTotal", "MemAvailable"))


def rss_of(pid):
    """Another process' resident set in bytes; 0 once it has gone."""
    try:
        return proc_fields(f"/proc/{pid}/status", ("VmRSS",)).get("VmRSS", 0)
    except OSError:
        return 0


def tree_rss(root_pid):
    """Resident bytes of a process and all its descendants (an MPI launcher's ranks); 0 once
    it has gone."""
    parents, rss = {}, {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/status") as f:
                status = f.read()
        except OSError:
            continue
        fields = dict(line.split(":", 1) for line in status.splitlines() if ":" in line)
        parents[int(entry)] = int(fields.get("PPid", "0"))
        rss[int(entry)] = int(fields.get("VmRSS", "0 kB").split()[0]) * 1024
    tree, frontier = {root_pid}, [root_pid]
    while frontier:
        pid = frontier.pop()
        children = [c for c, p in parents.items() if p == pid and c not in tree]
        tree.update(children)
        frontier.extend(children)
    return sum(rss.get(pid, 0) for pid in tree)


def reset_peak_rss():
    """Resets VmHWM to the current RSS (Linux >= 4.0); False when not possible."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def trim_heap():
    """Returns freed heap pages to the system, so that a baseline RSS holds live memory only."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def cpu_seconds():
    """User + system CPU seconds of this process so far, all threads."""
    import resource

    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


# --------------------------------------------------------------------------------------------
# Where things are
# --------------------------------------------------------------------------------------------

def site_dir():
    """The folder holding this meray package (a build's or an install's dist-packages)."""
    return os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def build_dir():
    """The build tree this package was built in, or None for an installed package."""
    folder = _paths.BUILD_DIR
    return folder if folder and os.path.isfile(os.path.join(folder, "CMakeCache.txt")) else None


def docs_dir():
    """The repository's docs/ folder, where the reports go by default."""
    return _paths.DOCS_DIR


def worker_env(**extra):
    """The environment of a worker: this one, with this package first on PYTHONPATH."""
    paths = [site_dir()] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    return dict(os.environ, PYTHONPATH=os.pathsep.join(paths), **extra)


# --------------------------------------------------------------------------------------------
# A virtual display
# --------------------------------------------------------------------------------------------

def rerun_under_xvfb(command):
    """Runs ``command`` (this program's own command line) again under ``xvfb-run -a`` when there
    is no DISPLAY for VTK's windows; returns its exit status, or None when this process has a
    display (or is the re-run). Raises OSError without xvfb-run."""
    if os.environ.get("DISPLAY") or os.environ.get(XVFB_MARKER):
        return None
    if not shutil.which("xvfb-run"):
        raise OSError("VTK's mappers need a DISPLAY or xvfb-run")
    return subprocess.call(["xvfb-run", "-a"] + list(command), env=worker_env(**{XVFB_MARKER: "1"}))


# --------------------------------------------------------------------------------------------
# Worker processes
# --------------------------------------------------------------------------------------------

WorkerRun = collections.namedtuple(
    "WorkerRun", "returncode stdout stderr peak_rss seconds killed timed_out")
WorkerRun.__doc__ = """A finished worker: exit status (negative when killed), its output, the
largest RSS seen while polling (bytes), wall seconds, why it was killed (text, or None) and
whether that was its timeout."""


def emit_result(result):
    """Prints a worker's result (JSON-serialisable) as the line the driver reads back."""
    print(RESULT_PREFIX + json.dumps(result), flush=True)


def last_result(stdout):
    """The last result a worker printed with emit_result, or None."""
    lines = [line for line in stdout.splitlines() if line.startswith(RESULT_PREFIX)]
    return json.loads(lines[-1][len(RESULT_PREFIX):]) if lines else None


def tail(text, lines=15):
    """The last lines of a worker's stderr, for a report."""
    return "\n".join((text or "").strip().splitlines()[-lines:])


def run_worker(command, env=None, timeout=None, memory_limit=None, report=None,
               report_seconds=60.0):
    """Runs a worker to its end, polling its RSS every POLL_SECONDS. It is killed after
    ``timeout`` seconds and, with a ``memory_limit`` (bytes), beyond that RSS or when the
    machine's MemAvailable falls under MIN_AVAILABLE_BYTES. While it runs,
    ``report(seconds, rss, peak, available)`` is called every ``report_seconds``."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(command, stdout=out, stderr=err, env=env)
        peak, killed, timed_out, last_report = 0, None, False, t0
        while True:
            try:
                proc.wait(timeout=POLL_SECONDS)
                break
            except subprocess.TimeoutExpired:
                pass
            rss = rss_of(proc.pid)
            peak = max(peak, rss)
            now = time.perf_counter()
            available = meminfo()["MemAvailable"]
            if memory_limit is not None and rss > memory_limit:
                killed = f"killed at {rss / GIB:.1f} GiB RSS (limit {memory_limit / GIB:.1f} GiB)"
            elif memory_limit is not None and available < MIN_AVAILABLE_BYTES:
                killed = (f"killed at {rss / GIB:.1f} GiB RSS: the machine had only "
                          f"{available / GIB:.2f} GiB available")
            elif timeout is not None and now - t0 > timeout:
                killed = (f"did not finish in {timeout / 60:g} min (RSS {rss / GIB:.1f} GiB, "
                          f"peak {peak / GIB:.1f} GiB, when stopped)")
                timed_out = True
            if killed:
                proc.kill()
                proc.wait()
                break
            if report is not None and now - last_report >= report_seconds:
                last_report = now
                report(now - t0, rss, peak, available)
        seconds = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        return WorkerRun(proc.returncode, out.read(), err.read(), peak, seconds, killed,
                         timed_out)


# --------------------------------------------------------------------------------------------
# Summaries
# --------------------------------------------------------------------------------------------

def median(values):
    return statistics.median(values)


def stats(values):
    """Median, min, max and count of the values that are not None; None when there are none."""
    values = [v for v in values if v is not None]
    if not values:
        return None
    return {"median": statistics.median(values), "min": min(values), "max": max(values),
            "n": len(values)}


def missing_rays(result):
    """The larger of a meray measurement's two frames' missing-ray counts
    (``GetLastMissingRayCount()``: covered pixels that were never walked), -1 where they were not
    counted (results recorded before the count existed)."""
    return max(result["first"].get("missing_rays", -1), result["later"].get("missing_rays", -1))


def fmt_duration(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 60:d}m{seconds % 60:02d}s"


# --------------------------------------------------------------------------------------------
# What was measured, where
# --------------------------------------------------------------------------------------------

def git_commit(folder):
    """The short commit hash of the git checkout at ``folder`` ('' outside one)."""
    return subprocess.run(["git", "-C", folder, "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True).stdout.strip()


def build_description(build):
    """Where the measured meray build comes from: its source tree, commit and tracked changes."""
    info = {"build_dir": build}
    try:
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            for line in f:
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    info["source_dir"] = line.split("=", 1)[1].strip()
                elif line.startswith("CMAKE_BUILD_TYPE:"):
                    info["build_type"] = line.split("=", 1)[1].strip()
    except OSError:
        pass
    src = info.get("source_dir")
    if src:
        try:
            info["commit"] = git_commit(src)
            info["tracked_changes"] = bool(subprocess.run(
                ["git", "-C", src, "status", "--porcelain", "-uno"], capture_output=True,
                text=True).stdout.strip())
        except OSError:
            pass
    return info


def cpu_info():
    """The first CPU's model name, clock (MHz) and cache size as /proc/cpuinfo gives them
    (text): keys cpu_model, cpu_mhz, cache, each left out when not there."""
    info = {}
    try:
        with open("/proc/cpuinfo") as f:
            lines = f.read().splitlines()
    except OSError:
        return info
    for key, field in (("model name", "cpu_model"), ("cpu MHz", "cpu_mhz"),
                       ("cache size", "cache")):
        found = [line.split(":", 1)[1].strip() for line in lines if line.startswith(key)]
        if found:
            info[field] = found[0]
    return info


def machine_and_load(load_before):
    """One line for a report: host, cores and the load average before (``os.getloadavg()``
    taken then) and now, after the runs."""
    return (f"{platform.node()}, {os.cpu_count()} cores, load average "
            f"{load_before[0]:.1f} before and {os.getloadavg()[0]:.1f} after the runs")


def machine_description():
    """CPU model, clock, cache, cores, memory, kernel and VTK version of this machine."""
    info = {"hostname": platform.node(), "kernel": platform.release(), "cores": os.cpu_count()}
    info.update(cpu_info())
    try:
        info["memory_gib"] = round(meminfo()["MemTotal"] / GIB, 1)
    except (OSError, KeyError):
        pass
    try:
        out = subprocess.run(
            [sys.executable, "-c",
             "import vtkmodules.vtkCommonCore as c; print(c.vtkVersion.GetVTKVersion())"],
            capture_output=True, text=True, timeout=60,
        )
        info["vtk_version"] = out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return info
