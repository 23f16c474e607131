"""Progress and abort: the mapper's ProgressEvent (monotonic to 1, topology then rays), an
observer's AbortExecute stopping a render (MERayError, the next render whole), and the
terminal bar of meray.progress and `meray render`: drawn on a pseudo-terminal, silent in a pipe."""

import io
import os
import pty
import select
import subprocess

import numpy as np
import pytest

import meray

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
LAUNCHER = os.path.join(ROOT, "bin", "meray")
DATA = os.environ.get("MERAY_DATA") or os.path.join(ROOT, "Data")


def make_scene(grid, size=256):
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    mapper.SetNumberOfThreads(2)
    prop = meray.default_property(grid.GetPointData().GetScalars().GetRange())
    volume = meray.make_volume(mapper, prop)
    camera = meray.fit_camera(volume.GetBounds(), azimuth=30.0, elevation=20.0)
    return mapper, volume, camera


class Recorder:
    """Records (progress, text) of every ProgressEvent; aborts once progress reaches `abort_at`."""

    def __init__(self, mapper, abort_at=None):
        self.mapper, self.abort_at, self.events = mapper, abort_at, []
        self.tag = mapper.AddObserver("ProgressEvent", self)

    def __call__(self, obj, event):
        self.events.append((obj.GetProgress(), obj.GetProgressText()))
        if self.abort_at is not None and obj.GetProgress() >= self.abort_at:
            obj.SetAbortExecute(1)

    def close(self):
        self.mapper.RemoveObserver(self.tag)

    def fractions(self):
        return [p for p, _ in self.events]


def monotonic_to_one(f):
    return bool(f) and all(0.0 <= a <= b <= 1.0 for a, b in zip(f, f[1:])) and f[-1] == 1.0


def test01_progress_events(rt20):
    mapper, volume, camera = make_scene(rt20)
    rec = Recorder(mapper)
    first = meray.render_array(mapper, volume, camera, 256, 256)
    assert mapper.GetLastFrameRebuiltTopology()
    assert monotonic_to_one(rec.fractions())
    texts = [t for _, t in rec.events]
    # The topology takes the first half, then the rays: each stage reported, in that order.
    assert texts[0] == "Building the topology" and texts[-1] == "Casting rays"
    assert max(p for p, t in rec.events if t == "Building the topology") <= 0.5
    # Coarse: about every 1 % of the work, never per ray.
    assert 4 <= len(rec.events) <= 400
    rec.events.clear()
    second = meray.render_array(mapper, volume, camera, 256, 256)
    assert not mapper.GetLastFrameRebuiltTopology()
    assert monotonic_to_one(rec.fractions())
    assert {t for _, t in rec.events} == {"Casting rays"}
    rec.close()
    np.testing.assert_array_equal(first, second)  # tolerance 0: observers change no pixel
    plain, v2, c2 = make_scene(rt20)
    np.testing.assert_array_equal(first, meray.render_array(plain, v2, c2, 256, 256))


@pytest.mark.parametrize("abort_at", [0.0, 0.3, 0.7])
def test02_abort(rt20, abort_at):
    """0 aborts the topology build, 0.7 the rays (0.3: the build, inside its neighbour search)."""
    fresh, v0, c0 = make_scene(rt20)
    expected = meray.render_array(fresh, v0, c0, 256, 256)
    mapper, volume, camera = make_scene(rt20)
    rec = Recorder(mapper, abort_at)
    with pytest.raises(meray.MERayError, match="abort"):
        meray.render_array(mapper, volume, camera, 256, 256)
    assert "abort" in mapper.GetLastErrorMessage()
    assert rec.fractions()[-1] < 1.0  # stopped early: never reached the end
    rec.close()
    again = meray.render_array(mapper, volume, camera, 256, 256)
    assert mapper.GetLastErrorMessage() == ""
    assert mapper.GetLastLostRayCount() == 0
    assert mapper.GetLastMissingRayCount() == 0
    np.testing.assert_array_equal(again, expected)  # tolerance 0: bit for bit


def test03_bar_on_a_terminal_only():
    from meray.progress import Progress

    master, slave = pty.openpty()
    try:
        with os.fdopen(os.dup(slave), "w") as tty:
            with Progress("work", total=10, unit="items", stream=tty) as bar:
                for k in range(10):
                    bar.update(k + 1)
                    bar.start -= 1.0  # one second per item, so rate and time left are known
        os.close(slave)
        out = read_all(master)
    finally:
        os.close(master)
    assert "\r" in out and "work [" in out and "100%" in out
    assert "items/s" in out and "left" in out
    pipe = io.StringIO()
    with Progress("work", total=10, unit="items", stream=pipe) as bar:
        for k in range(10):
            bar.update(k + 1)
        bar.print("a line", file=io.StringIO())
    assert pipe.getvalue() == ""


def test04_bar_text():
    from meray.progress import Progress

    bar = Progress("rays", total=200, unit="rays", enabled=False)
    bar.start -= 10.0
    bar.update(50)
    line = bar.text(80)
    assert line.startswith("rays [") and " 25%" in line
    assert "5.0 rays/s" in line and "0:30 left" in line  # 50 in 10 s: 150 left at 5/s
    assert len(bar.text(30)) <= 29  # never wider than the terminal (no wrapping)


def read_all(fd, timeout=120.0):
    chunks = []
    while True:
        ready, _, _ = select.select([fd], [], [], timeout)
        if not ready:
            break
        try:
            data = os.read(fd, 65536)
        except OSError:  # EIO: the other side closed
            break
        if not data:
            break
        chunks.append(data)
    return b"".join(chunks).decode("utf-8", "replace")


def run_cli(args, tmp_path, terminal):
    env = dict(os.environ)
    if os.environ.get("MERAY_BUILD"):
        env["MERAY_BUILD_DIR"] = os.environ["MERAY_BUILD"]
    env["MERAY_DATA"] = DATA
    cmd = ["env", "-u", "DISPLAY", LAUNCHER, *args]
    if not terminal:
        return subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True,
                              timeout=300)
    master, slave = pty.openpty()
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=env, stdin=slave, stdout=slave, stderr=slave)
    os.close(slave)
    try:
        out = read_all(master)
    finally:
        os.close(master)
    proc.wait(timeout=300)
    return proc.returncode, out


def test05_cli_bar(tmp_path):
    args = ["render", "--size", "1024x1024", "--frames", "2", "--threads", "2", "-o", "a.png"]
    status, out = run_cli(args, tmp_path, terminal=True)
    assert status == 0, out
    assert "\rframe 1/2 topology" in out and "\rframe 2/2 rays" in out and "rays/s" in out
    assert "wrote:" in out
    piped = run_cli(args, tmp_path, terminal=False)
    assert piped.returncode == 0, piped.stderr
    assert "\r" not in piped.stdout and "\r" not in piped.stderr
    assert "rays/s" not in piped.stdout + piped.stderr


def test06_off_reader_progress_and_abort(tmp_path):
    path = str(tmp_path / "rt8.off")
    writer = meray.vtkMERayOFFWriter()
    writer.SetFileName(path)
    writer.SetInputData(meray.data.rt_analytic(8))
    assert writer.Write() == 1
    reader = meray.vtkMERayOFFReader()
    reader.SetFileName(path)
    seen = []
    reader.AddObserver("ProgressEvent", lambda obj, event: seen.append(obj.GetProgress()))
    reader.Update()
    assert reader.GetLastErrorMessage() == ""
    cells = reader.GetOutput().GetNumberOfCells()
    assert cells > 0
    assert monotonic_to_one(seen) and len(seen) >= 50

    def stop(obj, event):
        if obj.GetProgress() >= 0.5:
            obj.SetAbortExecute(1)

    reader.AddObserver("ProgressEvent", stop)
    reader.Modified()
    reader.Update()
    assert "aborted" in reader.GetLastErrorMessage()
    assert reader.GetOutput().GetNumberOfCells() == 0
    reader.RemoveAllObservers()
    reader.Modified()
    reader.Update()
    assert reader.GetLastErrorMessage() == ""
    assert reader.GetOutput().GetNumberOfCells() == cells
