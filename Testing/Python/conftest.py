"""Shared fixtures and helpers for meray's Python tests.

* Makes ``import meray`` work from a build tree: when the package is not importable, the
  build's site directory (``$MERAY_BUILD/lib/python3/dist-packages``, or ``build/`` next to
  the sources) is put on ``sys.path``; so is ``Testing/Support`` (the modules the tests share
  with ``scripts/``: the oracle, its scenes, VTK windows).
* Dataset fixtures (scope=module): the combustion chamber, the limb, a 20^3 and a 4^3 analytic
  grid, the 3-hexahedra ``Data/ugrid.vtk``.
* ``tools``: helpers to build transfer functions, render in an off-screen render window and
  grab it, and compare images. Measured figures are collected with ``figures`` and printed in
  the terminal summary (and written to ``meray_figures.txt`` next to the build's test output).

Run: ``xvfb-run -a /usr/bin/python3 -m pytest Testing/Python`` (VTK's Python is
``/usr/bin/python3``; render windows need an X server).
"""

import math
import os
import sys
import types

import pytest

_HERE = os.path.dirname(os.path.abspath(__file__))
_SOURCE_ROOT = os.path.normpath(os.path.join(_HERE, os.pardir, os.pardir))
sys.path.insert(0, os.path.join(_HERE, os.pardir, "Support"))


def _ensure_meray_importable():
    try:
        import meray  # noqa: F401

        return
    except ImportError:
        pass
    builds = [os.environ.get("MERAY_BUILD"), os.path.join(_SOURCE_ROOT, "build")]
    for build in builds:
        if not build:
            continue
        for sub in ("lib/python3/dist-packages", "lib/python3/site-packages", "lib"):
            candidate = os.path.join(build, sub)
            if os.path.isdir(os.path.join(candidate, "meray")) and candidate not in sys.path:
                sys.path.insert(0, candidate)
                return


def meray_cli(*args, timeout=120):
    """bin/meray with these arguments as a user runs it (no DISPLAY, the build tree ctest
    names): the CompletedProcess, text output."""
    import subprocess

    env = dict(os.environ)
    if os.environ.get("MERAY_BUILD"):
        env["MERAY_BUILD_DIR"] = os.environ["MERAY_BUILD"]
    return subprocess.run(["env", "-u", "DISPLAY", os.path.join(_SOURCE_ROOT, "bin", "meray"),
                           *map(str, args)], capture_output=True, text=True, env=env,
                          timeout=timeout)


_ensure_meray_importable()
if not os.environ.get("MERAY_DATA") and os.path.isdir(os.path.join(_SOURCE_ROOT, "Data")):
    os.environ["MERAY_DATA"] = os.path.join(_SOURCE_ROOT, "Data")

import numpy as np  # noqa: E402

# meray and VTK are imported here so that every test module shares them, but a failure must not
# break the collection of test files that need neither: the fixtures re-raise it instead.
try:
    import meray
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.util.vtkConstants import VTK_STRING
    from vtkmodules.vtkCommonCore import vtkCommand
    from vtk_windows import Window, display_resample, shared_x_display

    _IMPORT_ERROR = None
except ImportError as error:  # pragma: no cover - only without a build or VTK
    _IMPORT_ERROR = error
    VTK_STRING = None

    def calldata_type(_type):
        return lambda f: f


def _require_meray():
    if _IMPORT_ERROR is not None:
        raise _IMPORT_ERROR


# ---------------------------------------------------------------------------------------------
# Datasets (module scope: each test file loads what it uses once)
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def combustion():
    """The combustion chamber, 215,040 tetrahedra, point scalars Density."""
    _require_meray()
    return meray.data.combustion_chamber()


@pytest.fixture(scope="module")
def limb():
    """The limb mesh, 58,977 tetrahedra, cell scalars chem_0 (also the active cell scalars)."""
    _require_meray()
    return meray.data.limb()


@pytest.fixture(scope="module")
def rt20():
    """vtkRTAnalyticSource on a 20^3-cell grid, 40,000 tetrahedra, point scalars RTData."""
    _require_meray()
    return meray.data.rt_analytic(20)


@pytest.fixture(scope="module")
def small_grid():
    """A valid 320-tet analytic grid (4^3 cells) used as the base of the bad inputs."""
    _require_meray()
    return meray.data.rt_analytic(4)


@pytest.fixture(scope="module")
def hexahedra():
    """Data/ugrid.vtk: a small grid of 3 hexahedra."""
    _require_meray()
    return meray.data.read_grid(os.path.join(meray.data.data_dir(), "ugrid.vtk"))


# ---------------------------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------------------------


def tet_grid(points, tets, point_scalars=None):
    """A vtkUnstructuredGrid of tetrahedra with double points and, if given, the point array "s"."""
    from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkPoints
    from vtkmodules.vtkCommonDataModel import VTK_TETRA, vtkUnstructuredGrid

    grid = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetDataTypeToDouble()
    for p in points:
        pts.InsertNextPoint(*p)
    grid.SetPoints(pts)
    grid.Allocate(len(tets))
    for t in tets:
        grid.InsertNextCell(VTK_TETRA, 4, list(t))
    if point_scalars is not None:
        s = vtkDoubleArray()
        s.SetName("s")
        for v in point_scalars:
            s.InsertNextValue(v)
        grid.GetPointData().SetScalars(s)
    return grid


def with_cells(grid, cells):
    """A grid with ``grid``'s points and point data and the cells ``cells``: (VTK type, point
    ids) pairs (a polyhedron's ids are its face stream)."""
    from vtkmodules.vtkCommonCore import vtkIdList
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

    out = vtkUnstructuredGrid()
    out.SetPoints(grid.GetPoints())
    out.GetPointData().ShallowCopy(grid.GetPointData())
    for kind, ids in cells:
        stream = vtkIdList()
        for i in ids:
            stream.InsertNextId(int(i))
        out.InsertNextCell(kind, stream)
    return out


def cell_points(grid, c):
    """The point ids of cell ``c`` of ``grid``, as a list."""
    from vtkmodules.vtkCommonCore import vtkIdList

    ids = vtkIdList()
    grid.GetCellPoints(c, ids)
    return [ids.GetId(k) for k in range(ids.GetNumberOfIds())]


def diagonal(bounds):
    return math.sqrt(sum((bounds[2 * i + 1] - bounds[2 * i]) ** 2 for i in range(3)))


def make_property(scalar_range, opacity, unit_distance, colors=None):
    """A colour ramp and a TWO-point opacity ramp 0 -> ``opacity`` whose nodes sit exactly at
    the ends of ``scalar_range`` (VTK's linear integrator ignores further opacity nodes)."""
    lo, hi = scalar_range
    if colors is None:
        colors = [(0.0, (0.1, 0.2, 0.9)), (0.5, (0.9, 0.9, 0.9)), (1.0, (0.9, 0.4, 0.1))]
    return meray.transfer_property([(lo + f * (hi - lo), rgb) for f, rgb in colors],
                                   [(lo, 0.0), (hi, opacity)], unit_distance)


def constant_property(value_range, attenuation, unit_distance=1.0, rgb=(1.0, 1.0, 1.0)):
    """Constant colour and constant opacity ``attenuation`` over ``value_range``."""
    lo, hi = value_range
    return meray.transfer_property([(lo, rgb), (hi, rgb)], [(lo, attenuation), (hi, attenuation)],
                                   unit_distance)


class ErrorCollector:
    """Observer collecting ErrorEvent messages of a VTK object (keeps them off stderr)."""

    def __init__(self, obj):
        self.obj = obj
        self.messages = []
        self.tag = obj.AddObserver(vtkCommand.ErrorEvent, self.on_error)

    @calldata_type(VTK_STRING)  # the message arrives as calldata
    def on_error(self, obj, event, calldata=None):
        self.messages.append(str(calldata) if calldata is not None else event)

    def close(self):
        self.obj.RemoveObserver(self.tag)


def render_in_window(mapper, prop, camera, width, height=None):
    """Renders one volume in a fresh off-screen window; returns (image, window)."""
    win = Window(width, height)
    win.add_volume(mapper, prop)
    image = win.render(camera)
    return image, win


def window_bytes(rgba):
    """What vtkMERayVolumeMapper's window shows of its float image (the same (h, w, 4) layout):
    each value rounded to the nearest byte: over a black background the mapper's float blend
    (vtkMERayWindowImage) is the value itself, rounded once by the framebuffer
    (test_window_display)."""
    return np.floor(np.clip(rgba, 0.0, 1.0) * 255.0 + 0.5) / 255.0


def covered(*images):
    """Pixels where any of the images is not background (some channel above 0)."""
    mask = np.zeros(images[0].shape[:2], dtype=bool)
    for im in images:
        mask |= im.max(axis=-1) > 0
    return mask


def rmse(a, b, mask=None):
    d = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    if mask is not None:
        d = d[mask]
    return float(np.sqrt(np.mean(d * d))) if d.size else 0.0


def luminance(rgba):
    return rgba[..., :3].mean(axis=-1)


def plane_actor(plane_z):
    """A black, unlit, opaque rectangle [-2, 0] x [-2, 2] in the plane z = plane_z."""
    from vtkmodules.vtkFiltersSources import vtkPlaneSource
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    plane = vtkPlaneSource()
    plane.SetOrigin(-2.0, -2.0, plane_z)
    plane.SetPoint1(0.0, -2.0, plane_z)
    plane.SetPoint2(-2.0, 2.0, plane_z)
    actor = vtkActor()
    actor.SetMapper(vtkPolyDataMapper())
    actor.GetMapper().SetInputConnection(plane.GetOutputPort())
    actor.GetProperty().SetColor(0.0, 0.0, 0.0)
    actor.GetProperty().LightingOff()
    return actor


def camera(bounds, azimuth, elevation, parallel, zoom=1.0, view_angle=30.0):
    return meray.fit_camera(bounds, azimuth=azimuth, elevation=elevation, zoom=zoom,
                            parallel=parallel, view_angle=view_angle)


_TOOLS = types.SimpleNamespace(
    diagonal=diagonal,
    make_property=make_property,
    constant_property=constant_property,
    ErrorCollector=ErrorCollector,
    Window=Window,
    shared_x_display=shared_x_display,
    render_in_window=render_in_window,
    display_resample=display_resample,
    window_bytes=window_bytes,
    covered=covered,
    rmse=rmse,
    luminance=luminance,
    camera=camera,
    plane_actor=plane_actor,
)


@pytest.fixture(scope="session")
def tools():
    """Helper functions shared by the tests (see conftest.py)."""
    _require_meray()
    return _TOOLS


# ---------------------------------------------------------------------------------------------
# Measured figures: tests record them; they are printed in the terminal summary.
# ---------------------------------------------------------------------------------------------

_FIGURES = []


@pytest.fixture(scope="session")
def figures():
    """``figures(name, text)`` records a measured figure for the end-of-run summary."""

    def record(name, text):
        line = f"{name}: {text}"
        _FIGURES.append(line)
        print(line)

    return record


def pytest_terminal_summary(terminalreporter):
    if not _FIGURES:
        return
    terminalreporter.section("meray measured figures")
    for line in _FIGURES:
        terminalreporter.write_line(line)
    build = os.environ.get("MERAY_BUILD")
    if build and os.path.isdir(os.path.join(build, "Testing", "Temporary")):
        names = sorted({os.path.basename(os.path.normpath(str(a).split("::")[0])) for a in
                        terminalreporter.config.args}) or ["tests"]
        stem = "_".join(os.path.splitext(n)[0] for n in names)[:80]
        path = os.path.join(build, "Testing", "Temporary", f"{stem}_figures.txt")
        try:
            with open(path, "w") as f:
                f.write("\n".join(_FIGURES) + "\n")
        except OSError:
            pass
