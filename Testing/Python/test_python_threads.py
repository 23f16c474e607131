"""Renders in Python threads (issue 25 item 8).

VTK 9.1's wrapping holds the global interpreter lock through every wrapped call: a render in
one thread stopped every other Python thread (a GUI's, a server's, a second render) until it
returned. The mapper now releases the lock while it builds the topology and casts rays. Shown
by a pure-Python counter thread, which can only count while no other thread holds the lock:
during a render it counts at its full rate now (share ~1.0 on two cores) and at 0.04 of it
before; and by two renders in two threads whose images equal the same renders one after the
other.
"""

import threading
import time

import numpy as np
import pytest

import meray
from vtkmodules.vtkCommonCore import vtkCommand

SIZE = 192
LONG = 512  # a frame of ~0.2 s, long against the ~10 ms of Python around it
# The counter's share of its free rate below which the lock was held; measured: 0.04 held,
# 0.99-1.02 released (a machine whose two cores do not scale would give ~0.5).
SHARE = 0.3


def scene(grid, threads=1):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetNumberOfThreads(threads)
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    prop = meray.transfer_property([(lo, (1, 0.5, 0.2)), (hi, (0.2, 0.5, 1))],
                                   [(lo, 0.0), (hi, 1.0)], 2.0)
    return m, meray.make_volume(m, prop), meray.fit_camera(grid.GetBounds(), 30.0, 20.0)


class Counter:
    """A thread that counts in pure Python as long as it runs."""

    def __init__(self):
        self.count = 0
        self.stop = False
        self.thread = threading.Thread(target=self.run, daemon=True)

    def run(self):
        while not self.stop:
            self.count += 1

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *args):
        self.stop = True
        self.thread.join()


def counted_during(call):
    """How far the counter thread got during `call()`, the seconds it took, what it returned."""
    with Counter() as counter:
        while counter.count < 1000:  # running before the call
            pass
        before, start = counter.count, time.perf_counter()
        result = call()
        during, seconds = counter.count - before, time.perf_counter() - start
    return during, seconds, result


def share_during(call):
    """The counter's rate during `call()` as a share of its rate while this thread sleeps (the
    lock free), and what `call()` returned."""
    free, free_seconds, _ = counted_during(lambda: time.sleep(0.2))
    during, seconds, result = counted_during(call)
    return during / seconds / (free / free_seconds), result


@pytest.fixture(scope="module")
def grid():
    return meray.data.rt_analytic(36)  # 233,280 tetrahedra: a few hundred ms a frame


def test01_other_threads_run_during_a_render(grid):
    """A first frame (topology build and rays) and a later one, RenderToImage on one thread:
    the counter thread counts on through both."""
    m, vol, cam = scene(grid)
    first, image = share_during(lambda: meray.render_array(m, vol, cam, LONG, LONG))
    later, again = share_during(lambda: meray.render_array(m, vol, cam, LONG, LONG))
    assert (image[..., 3] > 0.01).sum() > 20000, "the view must cover > 20,000 pixels"
    assert np.array_equal(image, again)
    assert first > SHARE and later > SHARE, (
        f"the counter ran at {first:.2f} and {later:.2f} of its rate during the first and a "
        f"later frame ({m.GetLastRenderSeconds():.3f} s): the lock was held")


def test02_two_threads_render_two_grids_as_one_after_the_other(grid):
    """Two mappers, two grids, two threads, at once (each mapper on two threads of its own):
    each image equals the same mapper's image rendered alone (tolerance 0)."""
    other = meray.data.combustion_chamber()
    scenes = [scene(grid, 2), scene(other, 2)]
    alone = [meray.render_array(m, v, c, SIZE, SIZE) for m, v, c in
             [scene(grid, 2), scene(other, 2)]]
    results = [None, None]
    errors = []

    def work(k):
        try:
            m, v, c = scenes[k]
            results[k] = [meray.render_array(m, v, c, SIZE, SIZE) for _ in range(3)]
        except Exception as error:  # reported below, not lost in the thread
            errors.append(error)

    workers = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert not errors, errors
    for k in range(2):
        for image in results[k]:
            assert np.array_equal(image, alone[k]), (
                f"grid {k}: max |threaded - alone| = {float(np.abs(image - alone[k]).max()):.3g}; "
                "tolerance 0")


def test03_python_progress_observer_during_a_released_render(grid):
    """A Python observer of the mapper's progress, called while the lock is released: the
    mapper takes it back for the call (without, Python would run without its lock and crash),
    from a thread that is not the main one."""
    m, vol, cam = scene(grid)
    seen = []
    m.AddObserver(vtkCommand.ProgressEvent, lambda obj, event: seen.append(obj.GetProgress()))
    results = {}

    def work():
        results["share"], results["image"] = share_during(
            lambda: meray.render_array(m, vol, cam, LONG, LONG))

    worker = threading.Thread(target=work)
    worker.start()
    worker.join()
    assert len(seen) > 10 and seen == sorted(seen) and seen[-1] == pytest.approx(1.0, abs=1e-12), seen[:5]
    assert (results["image"][..., 3] > 0.01).sum() > 20000


def test04_window_render_releases_the_lock(grid):
    """Render() through a render window, as users call it, with a new topology to build: the
    counter counts on."""
    from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow

    m, vol, cam = scene(grid)
    ren = vtkRenderer()
    ren.AddVolume(vol)
    ren.SetActiveCamera(cam)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(LONG, LONG)
    win.AddRenderer(ren)
    win.Render()
    m.SetInputData(meray.data.rt_analytic(30))
    share, _ = share_during(win.Render)
    assert m.GetLastErrorMessage() == ""
    assert share > SHARE, f"the counter ran at {share:.2f} during a window render: the lock was held"
    win.Finalize()
