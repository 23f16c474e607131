"""The MERay ParaView plugin, driven through bin/meray pvbatch / paraview (ParaView 5.11 with its
own VTK 9.2) and checked against the meray VTK module (Debian's VTK 9.1, this interpreter).

Run by ctest from the plugin build (Plugin/Testing/CMakeLists.txt) with /usr/bin/python3:
  MERAY_SOURCE_DIR  the repository     MERAY_BUILD  the VTK-module build tree (its paraview/ holds the plugin)
  MERAY_TEST_OUTPUT scratch directory for images and grids
"""
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import vtk
from vtkmodules.util.numpy_support import vtk_to_numpy

import meray
from meray.render import read_png as read_png_bytes, write_png

from plugin_support import BUILD, OUT, SOURCE, run_meray

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(SOURCE / "Testing" / "Python"))
# What the VTK module's tests import besides each other (test_quadratic_cells: the oracle).
sys.path.insert(0, str(SOURCE / "Testing" / "Support"))
import meshes  # noqa: E402  (the VTK module's test meshes)
import xscreen  # noqa: E402  (the VTK module's screen reader)
SCENE = HERE / "paraview_scene.py"

# Window images against the VTK-module image in bytes (window_bytes): a value within float
# rounding of a half byte may round the other way (measured max 0/255 here; 1.01/255 when the
# display helper still resampled the image).
WINDOW_TOL = 1.0
# Parallel against serial (bytes): each rank's image is composited in bytes by ParaView.
MPI_TOL_MAX = 6.0
MPI_TOL_MEAN = 0.5


def run(args, timeout=600):
    """bin/meray with ParaView's environment only: this interpreter's PYTHONPATH holds VTK 9.1."""
    return run_meray(args, timeout=timeout)


def scene(name, *extra, ranks=None):
    """Renders paraview_scene.py; returns (image as float bytes, JSON record)."""
    OUT.mkdir(parents=True, exist_ok=True)
    prefix = OUT / name
    np_args = ["--np", ranks] if ranks else []
    result = run(["pvbatch", *np_args, SCENE, "--out", prefix, *extra])
    assert result.returncode == 0, f"pvbatch failed ({result.returncode}):\n{result.stderr[-3000:]}"
    return read_png(prefix.with_suffix(".png")), json.loads(prefix.with_suffix(".json").read_text())


def read_png(path):
    """A PNG's RGB in float byte units, rows top first."""
    return read_png_bytes(path)[..., :3].astype(np.float64)


def window_bytes(rgba):
    """What the mapper's window shows of a viewport-sized image (as Testing/Python/conftest.py):
    every value rounded to the nearest byte (the mapper uploads each pixel as 2 x 2 texels, so the
    display helper's linear filter returns the pixel's own byte). (h, w, 4) floats in [0, 1]
    -> byte units."""
    return np.floor(np.clip(rgba, 0.0, 1.0) * 255.0 + 0.5)


def vtk_module_float(grid_path, record, integrator=meray.vtkMERayVolumeMapper.PREINTEGRATED_INTEGRATOR,
                     camera=None, clip=None):
    """The same scene with the VTK module: same grid, transfer functions, camera (the record's,
    or `camera` in the record's form) and size. Premultiplied float RGBA, (h, w, 4), rows top
    first."""
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(grid_path))
    reader.Update()
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    mapper.SetScalarModeToUsePointFieldData()
    mapper.SelectScalarArray("RTData")
    mapper.SetIntegrator(integrator)
    if clip is not None:
        mapper.RayClippingOn()
        mapper.SetRayClipBox(*clip)
    lo, hi = record["range"]
    color = vtk.vtkColorTransferFunction()
    color.AddRGBPoint(lo, 0.1, 0.2, 0.9)
    color.AddRGBPoint(hi, 0.9, 0.4, 0.1)
    opacity = vtk.vtkPiecewiseFunction()
    opacity.AddPoint(lo, 0.0)
    opacity.AddPoint(hi, 1.0)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(record["unit_distance"])
    prop.SetInterpolationTypeToLinear()
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    cam = vtk.vtkCamera()
    c = camera or record["camera"]
    cam.SetPosition(c["position"])
    cam.SetFocalPoint(c["focal_point"])
    cam.SetViewUp(c["view_up"])
    cam.SetViewAngle(c["view_angle"])
    cam.SetClippingRange(c["clipping_range"])
    w, h = record["size"]
    rgba = vtk.vtkFloatArray()
    assert mapper.RenderToImage(volume, cam, w, h, rgba), mapper.GetLastErrorMessage()
    assert mapper.GetLastLostRayCount() == 0, "lost rays (tolerance 0)"
    return vtk_to_numpy(rgba).reshape(h, w, 4)[::-1]


def vtk_module_render(grid_path, record, integrator=meray.vtkMERayVolumeMapper.PREINTEGRATED_INTEGRATOR):
    """vtk_module_float over the black background, rounded to bytes as a window holds it."""
    return window_bytes(vtk_module_float(grid_path, record, integrator))[..., :3]


@pytest.fixture
def figures(capsys):
    """Records a measured figure: printed past pytest's capture and kept in OUT/figures.txt."""
    def record(name, text):
        with capsys.disabled():
            print(f"\n{name}: {text}")
        OUT.mkdir(parents=True, exist_ok=True)
        with open(OUT / "figures.txt", "a") as f:
            f.write(f"{name}: {text}\n")
    return record


@pytest.fixture(scope="module")
def serial():
    image, record = scene("serial", "--save-grid", OUT / "serial.vtu")
    return image, record


def test01_plugin_offers_me_ray(serial):
    """The plugin loads by itself and ME-Ray is in the stock Volume representation's list (an
    unknown name would be accepted silently and render with Projected tetra)."""
    _, record = serial
    assert record["representation_ok"], "SetRepresentationType('Volume') returned False"
    assert record["available"] == [
        "Projected tetra", "Z sweep", "Bunyk ray cast", "Resample To Image", "ME-Ray"
    ], record["available"]
    assert record["mapper"] == "ME-Ray"
    assert record["properties"] == {
        "MERayCellInterpolation": "Faces",
        "MERayCellOrder": "Auto",
        "MERayImageSampleDistance": 1.0,
        "MERayIntegrator": "PreIntegrated",
        "MERayInteractiveSampleDistance": 4.0,
        "MERayMaximumOpacity": 0.99,
        "MERayMode": "EME",
        "MERayNumberOfThreads": 0,
        "MERayPreIntegrationTableSize": 128,
        "MERaySkipEmptyCells": 1,
    }, "defaults"


def test02_image_equals_vtk_module_render(serial):
    """The pvbatch image equals the VTK module's RenderToImage of the same grid and camera
    in bytes (the window shows the mapper's image): max difference within WINDOW_TOL bytes, every
    pixel."""
    image, record = serial
    reference = vtk_module_render(OUT / "serial.vtu", record)
    assert reference.max() > 100, "the scene must be visible"
    err = np.abs(image - reference)
    assert err.max() <= WINDOW_TOL, f"max |ParaView - VTK module| {err.max():.2f}/255; tolerance {WINDOW_TOL}/255"


def test03_settings_from_python_take_effect(serial):
    """display.MERayIntegrator = 'Thesis' (a string, as a user types it) renders the Thesis
    integrator: it equals the VTK module's Thesis image and differs from the default image;
    display.MERayMode = 'ME' renders the same image as EME."""
    default, _ = serial
    thesis, record = scene("thesis", "--set", "MERayIntegrator=Thesis")
    assert record["properties"]["MERayIntegrator"] == "Thesis"
    reference = vtk_module_render(OUT / "serial.vtu", record, meray.vtkMERayVolumeMapper.THESIS_INTEGRATOR)
    err = np.abs(thesis - reference)
    assert err.max() <= WINDOW_TOL, f"Thesis: max |ParaView - VTK module| {err.max():.2f}/255; tolerance {WINDOW_TOL}/255"
    change = np.abs(thesis - default).max()
    assert change >= 5.0, f"the integrator must change the image: max change {change:.1f}/255 (at least 5)"
    me, record = scene("me", "--set", "MERayMode=ME")
    assert record["properties"]["MERayMode"] == "ME"
    assert np.abs(me - default).max() <= 1.0, "ME and EME: the same image within 1/255"


def test13_opaque_slice_stops_the_rays(serial, figures):
    """An opaque slice through the volume in the same pvbatch view (x = 2, the camera on the
    +x side): where the plane is, the picture is the volume in front of it (the VTK module's
    render clipped to x >= 2) over the plane's colour (the plane rendered alone); elsewhere the
    whole volume. Every pixel within WINDOW_TOL + 1 bytes (the plane's shading and the volume's
    two roundings)."""
    image, record = scene("slice", "--slice", "2")
    plane = read_png(OUT / "slice_slice.png")
    on_plane = plane.max(axis=-1) > 0
    whole = vtk_module_float(OUT / "serial.vtu", record)
    front = vtk_module_float(OUT / "serial.vtu", record,
                             clip=(2.0, float("inf"), -float("inf"), float("inf"),
                                   -float("inf"), float("inf")))
    expected = np.where(on_plane[..., None],
                        front[..., :3] + (1.0 - front[..., 3:4]) * plane / 255.0, whole[..., :3])
    expected = np.floor(np.clip(expected, 0.0, 1.0) * 255.0 + 0.5)
    err = np.abs(image - expected)
    hidden = on_plane & (np.abs(whole[..., :3] - front[..., :3]).max(axis=-1) > 10 / 255)
    figures("P opaque slice", f"{int(on_plane.sum())} plane pixels ({int(hidden.sum())} where "
            f"it hides > 10/255 of the volume): max |pvbatch - model| {err.max():.0f}/255")
    assert on_plane.sum() > 2000 and hidden.sum() > 500, "the plane must hide part of the volume"
    assert err.max() <= WINDOW_TOL + 1, f"max |pvbatch - model| {err.max():.0f}/255"


def test15_quadratic_cells_through_the_representation(serial):
    """Issue 24 item 2 in ParaView: the serial scene's grid with its tetrahedra made 10-node
    (mid-edge nodes at the middle, RTData there the mean of the ends), loaded in pvbatch and
    shown as Volume with ME-Ray, no setting changed: the window equals the VTK module's
    RenderToImage of the same file (WINDOW_TOL bytes) and the linear grid's picture within a
    byte (the same geometry and field, cut into smaller cells)."""
    from cell_scenes import elevate

    image, record = serial
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(OUT / "serial.vtu"))
    reader.Update()
    quadratic = elevate(reader.GetOutput(), {10: 24}, array="RTData")
    path = OUT / "quadratic.vtu"
    writer = vtk.vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(quadratic)
    assert writer.Write() == 1
    shown, shown_record = scene("quadratic", "--grid", path)
    assert shown_record["range"] == record["range"]
    reference = vtk_module_render(path, shown_record)
    err = np.abs(shown - reference)
    assert reference.max() > 100 and err.max() <= WINDOW_TOL, (
        f"max |ParaView - VTK module| {err.max():.2f}/255; tolerance {WINDOW_TOL}/255")
    linear = np.abs(shown - image)
    assert linear.max() <= 1.0, f"max |10-node - 4-node| {linear.max():.2f}/255; tolerance 1/255"


def test08_interactive_renders_cast_fewer_rays():
    """ParaView's interactive renders (camera moving) give the volume about 1/5 s: ME-Ray casts
    rays further apart (up to MERayInteractiveSampleDistance, 4 px), and the next still render
    returns to MERayImageSampleDistance (1 px). The mapper spreads rays only when the last
    still render took longer than that budget, so the scene is made slow on any machine: 512²
    with the Reference integrator (seconds a frame here, many times the budget)."""
    _, record = scene("interactive", "--interactive", "--size", "512", "512",
                      "--set", "MERayIntegrator=Reference")
    assert record["still_render"]["sample_distance"] == 1.0
    still_seconds = record["still_render"]["seconds"]
    interactive = record["interactive_render"]["sample_distance"]
    assert 1.0 < interactive <= 4.0, (
        f"interactive sample distance {interactive} (expected in (1, 4]) after a still render "
        f"of {still_seconds:.2f} s")
    assert record["still_render_after"]["sample_distance"] == 1.0


def test04_two_ranks_equal_serial(serial):
    """pvbatch --mpi on 2 ranks: ParaView splits the grid, each rank renders its part with
    ME-Ray, ordered compositing joins them. The oblique view looks across the split. The image
    equals the serial one within MPI_TOL_MAX bytes (mean MPI_TOL_MEAN), and each rank's timer
    log has the mapper's times and its part of the grid."""
    image, _ = serial
    parallel, record = scene("mpi2", "--timer-log", ranks=2)
    assert record["ranks"] == 2, f"pvbatch ran on {record['ranks']} ranks"
    err = np.abs(parallel - image)
    assert err.max() <= MPI_TOL_MAX and err.mean() <= MPI_TOL_MEAN, (
        f"2 ranks vs serial: max {err.max():.1f}/255 (tolerance {MPI_TOL_MAX}), "
        f"mean {err.mean():.3f}/255 (tolerance {MPI_TOL_MEAN})")
    # Every rank's timer log, gathered by ParaView to rank 0, has the mapper's entries: both
    # ranks rendered with ME-Ray, and their parts together cover the whole grid: each has the
    # cells of its region and those straddling its faces (duplicated boundary cells).
    logs = record["timer_logs"]["first"]
    assert sorted(logs) == ["0", "1"], f"timer logs of ranks {sorted(logs)}"
    counts = {}
    for rank, lines in logs.items():
        assert any(line.strip().startswith("ME-Ray rays,") for line in lines), (
            f"rank {rank}: no ME-Ray ray time in its timer log:\n" + "\n".join(lines))
        marks = [m for m in (re.search(r"ME-Ray rank: (\d+) cells, (\d+) rays, [0-9.]+ px "
                                       r"apart, peak memory (\d+) KiB", line) for line in lines)
                 if m]
        assert marks, f"rank {rank}: no ME-Ray rank entry in its timer log"
        counts[rank] = [int(v) for v in marks[-1].groups()]
    cells = [c[0] for c in counts.values()]
    assert 40000 <= sum(cells) <= 46000 and max(cells) < 40000, (
        f"cells per rank {cells}: not 40,000 split with a layer of shared boundary cells")
    assert all(c[1] > 0 and c[2] > 0 for c in counts.values()), f"rays, peak KiB: {counts}"


# Parallel against serial at the seams, exact clipping (bytes): each rank's image is rounded to
# bytes before ParaView composites them, which alone gives up to 2/255.
SEAM_TOL = 2.0
SEAM_SCENE = HERE / "seam_scene.py"
# The eye in the plane x = 0, looking along +y: ParaView's first cut (the median in x of these
# meshes) runs down the middle of the image, and with 3 and 4 ranks the cuts in y lie across
# the view.
SEAM_CAMERA = "0,-30,0.5,0,0,0.5"


@pytest.fixture(scope="module")
def seam_grids():
    OUT.mkdir(parents=True, exist_ok=True)
    grids = {"delaunay": meshes.delaunay_grid(), "hollow": meshes.hollow_grid(),
             "hexahedra": meshes.warped_hexahedra()}
    paths = {}
    for name, grid in grids.items():
        paths[name] = OUT / f"seam_{name}.vtu"
        writer = vtk.vtkXMLUnstructuredGridWriter()
        writer.SetFileName(str(paths[name]))
        writer.SetInputData(grid)
        writer.Write()
    return paths


def seam_images(paths, prefix, ranks=None):
    args = ["pvbatch", *(["--np", ranks] if ranks else []), SEAM_SCENE, "--out", OUT / prefix,
            f"--camera={SEAM_CAMERA}", "--set", "MERayMaximumOpacity=1.0"]
    for name, path in paths.items():
        args += ["--grid", f"{name}={path}"]
    result = run(args)
    assert result.returncode == 0, f"pvbatch failed ({result.returncode}):\n{result.stderr[-3000:]}"
    return {name: read_png(OUT / f"{prefix}_{name}.png") for name in paths}


def test12_ranks_equal_serial_at_the_seams(seam_grids, figures):
    """pvbatch --mpi on 2, 3 and 4 ranks against serial, with ME-Ray on meshes whose large cells
    straddle the ranks' regions (a coarse Delaunay ball, the same with a cavity and a slot, warped
    hexahedra), seen with the eye in the first cut plane: every pixel within SEAM_TOL bytes. The
    representation asks for duplicated boundary cells and clips each rank's rays to its region;
    with ParaView's own assignment of each cell to one region these seams were off by up to
    25/255 (16 on the Delaunay ball; 111/255 with a denser transfer function,
    docs/paraview_seams.md)."""
    serial = seam_images(seam_grids, "seam_serial")
    for name, image in serial.items():
        assert image.max() > 100 and (image.max(axis=-1) > 10).mean() > 0.2, f"{name}: framing"
    worst = {}
    for ranks in (2, 3, 4):
        parallel = seam_images(seam_grids, f"seam_np{ranks}", ranks)
        for name, image in parallel.items():
            err = np.abs(image - serial[name])
            worst[(name, ranks)] = (err.max(), int((err.max(axis=-1) > SEAM_TOL).sum()))
    figures("P seams", ", ".join(f"{n} np{r} max {e:.0f}/255" for (n, r), (e, _) in worst.items()))
    bad = {key: v for key, v in worst.items() if v[0] > SEAM_TOL}
    assert not bad, f"parallel vs serial beyond {SEAM_TOL}/255 (max, pixels): {bad}"


def test14_seams_study_runs(figures):
    """scripts/paraview_seams.py --quick (the worst case at 2 ranks, 160², ME-Ray and Projected
    tetra) runs through and writes its report, and in it ME-Ray's parallel image equals its
    serial one within SEAM_TOL where Projected tetra's, with each cell on one rank, does not
    (measured 19/255 at 400²)."""
    out = OUT / "seams-study"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["MERAY_BUILD_DIR"] = str(BUILD)
    result = subprocess.run(
        [sys.executable, str(SOURCE / "scripts" / "paraview_seams.py"), "--quick",
         "--mappers", "ME-Ray", "Projected tetra", "--output-dir", str(out)],
        env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"paraview_seams.py failed:\n{result.stderr[-3000:]}"
    doc = json.loads((out / "paraview_seams.json").read_text())
    assert (out / "paraview_seams.md").read_text().startswith("`"), "the report's command line"
    runs = doc["scenes"]["worst"]["runs"]
    parallel = [run for run in (runs.values() if isinstance(runs, dict) else runs)
                if run.get("ranks") == 2]
    assert parallel, f"no 2-rank run in {list(runs)}"
    mappers = parallel[0]["mappers"]
    me, pt = mappers["ME-Ray"]["vs_serial"]["max"], mappers["Projected tetra"]["vs_serial"]["max"]
    figures("P seams study --quick", f"worst case, 2 ranks: ME-Ray {me:.0f}/255, Projected tetra "
            f"{pt:.0f}/255")
    assert me <= SEAM_TOL, f"ME-Ray 2 ranks vs serial {me}/255; tolerance {SEAM_TOL}"
    assert pt > SEAM_TOL, f"Projected tetra {pt}/255: the scene no longer has a seam to get wrong"


@pytest.mark.parametrize(
    "case, message",
    [
        ("no-scalars", "is not coloured by an array"),
        ("string-array", "array 'label' is not numeric (vtkStringArray)"),
        ("2d-cells", "the input grid has no 3D cells"),
        ("empty", None),
    ],
)
def test05_bad_input_reports_and_does_not_crash(case, message):
    """Grids ME-Ray cannot render, shown as Volume with ME-Ray: an error message that says why
    (an empty grid: nothing to say), and pvbatch goes on to the next render and exits 0."""
    result = run(["pvbatch", HERE / "bad_input.py", case])
    assert result.returncode == 0, f"pvbatch failed ({result.returncode}):\n{result.stderr[-3000:]}"
    assert f"CASE {case} rendered" in result.stdout
    errors = [line for line in result.stderr.splitlines() if "ERR|" in line]
    if message is None:
        assert not errors, errors
    else:
        assert any(message in line for line in errors), result.stderr[-3000:]


def test06_launcher_usage_errors():
    """bin/meray pvbatch without a script, with a missing one or a bad --np: a one-line error."""
    assert run(["pvbatch"]).returncode == 2
    missing = run(["pvbatch", OUT / "no-such-script.py"])
    assert missing.returncode == 1 and "no such script" in missing.stderr
    bad = run(["pvbatch", "--np", "zero", SCENE])
    assert bad.returncode == 1 and "--np needs a positive number" in bad.stderr


# --------------------------------------------------------------------------------------------
# The GUI as a person sees it: the real ParaView client on an X server of the test's own, its
# pixels read from the X server (xwd), the mouse moved with xdotool.
# --------------------------------------------------------------------------------------------

# The view's background (bytes): no other part of the GUI has this colour, so the pixels that have
# it outline the render view on the screen.
GUI_BACKGROUND = (40, 60, 90)
# The screen against the VTK module's float image blended over the background: the mapper blends
# in float and the framebuffer rounds once (measured max 0.5/255).
GUI_TOL = 1.0
GUI_SCENE = ["--gui", "--background", *map(str, GUI_BACKGROUND)]
INTEGRATORS = {"PreIntegrated": meray.vtkMERayVolumeMapper.PREINTEGRATED_INTEGRATOR,
               "Reference": meray.vtkMERayVolumeMapper.REFERENCE_INTEGRATOR}
# ParaView's log lines (vtkLogger: "WARN|", "ERR|"), VTK's OpenGL error reports.
GL_TROUBLE = re.compile(r"WARN\||ERR\||OpenGL error|Error in cache state")


class Gui:
    """`bin/meray paraview paraview_scene.py --gui ...` on its own Xvfb, with a fresh settings
    folder (no welcome dialog, no state of earlier runs)."""

    def __init__(self, prefix, integrator):
        self.prefix, self.integrator = prefix, integrator
        for suffix in (".json", ".frames"):
            prefix.with_suffix(suffix).unlink(missing_ok=True)
        config = OUT / "gui-config" / "ParaView"
        config.mkdir(parents=True, exist_ok=True)
        (config / "ParaView5.11.0.ini").write_text("[General]\nGeneralSettings.ShowWelcomeDialog=0\n")
        self.x = xscreen.Xvfb(1600, 1000)
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
        env = self.x.env(env)
        env.update(MERAY_BUILD_DIR=str(BUILD), XDG_CONFIG_HOME=str(OUT / "gui-config"),
                   MERAY_SCENE_ARGS=" ".join(["--out", str(prefix), *GUI_SCENE, "--set",
                                              f"MERayIntegrator={integrator}"]))
        self.log = open(prefix.with_suffix(".log"), "w")
        self.process = subprocess.Popen([str(SOURCE / "bin" / "meray"), "paraview", str(SCENE)],
                                        env=env, stdout=self.log, stderr=subprocess.STDOUT)
        try:
            record = prefix.with_suffix(".json")  # renamed into place once complete
            deadline = time.monotonic() + 300
            while not record.exists():
                assert self.process.poll() is None, (
                    f"paraview exited ({self.process.returncode}):\n{self.output()}")
                assert time.monotonic() < deadline, f"no scene after 300 s:\n{self.output()}"
                time.sleep(0.5)
            self.record = json.loads(record.read_text())
        except BaseException:
            self.close()  # the GUI stays up by design: never leave it (or its X server) behind
            raise

    def output(self):
        self.log.flush()
        return self.prefix.with_suffix(".log").read_text(errors="replace")[-4000:]

    def frames(self):
        path = self.prefix.with_suffix(".frames")
        return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]

    def settle(self, quiet=6.0, timeout=180.0):
        """Waits until no frame has been logged for `quiet` seconds; returns the frames."""
        deadline = time.monotonic() + timeout
        count, since = -1, time.monotonic()
        while time.monotonic() < deadline:
            n = len(self.frames())
            if n != count:
                count, since = n, time.monotonic()
            elif time.monotonic() - since >= quiet:
                return self.frames()
            assert self.process.poll() is None, f"paraview exited:\n{self.output()}"
            time.sleep(0.25)
        raise AssertionError(f"the GUI kept rendering for {timeout} s")

    def view(self):
        """The render view's pixels as the X server shows them, found by their background, and
        the whole screen."""
        screen = self.x.grab()
        box = xscreen.region_of_colour(screen, GUI_BACKGROUND)
        assert box is not None, "no pixel of the view's background on the screen"
        top, bottom, left, right = box
        return screen[top:bottom, left:right].astype(np.float64), screen, box

    def close(self):
        xscreen.stop(self.process, timeout=20)
        self.log.close()
        self.x.close()


@pytest.fixture(scope="module")
def gui(serial):
    """The GUI with the default integrator (frames of a fraction of a second)."""
    session = Gui(OUT / "gui", "PreIntegrated")
    yield session
    session.close()


@pytest.fixture(scope="module")
def slow_gui(serial):
    """The GUI with the Reference integrator: a still frame takes seconds, so ParaView's
    interactive frames (a fraction of a second each) make the mapper spread its rays."""
    session = Gui(OUT / "gui_slow", "Reference")
    yield session
    session.close()


def gui_reference(gui, camera, size=None):
    """The VTK module's picture of the GUI's scene at `camera` (and `size`), blended over the
    view's background and rounded, in bytes."""
    record = dict(gui.record, size=size or gui.record["size"])
    rgba = vtk_module_float(OUT / "serial.vtu", record, INTEGRATORS[gui.integrator], camera)
    bg = np.asarray(GUI_BACKGROUND, dtype=np.float64) / 255.0
    return np.floor(np.clip(rgba[..., :3] + bg * (1.0 - rgba[..., 3:4]), 0.0, 1.0) * 255.0 + 0.5)


def save_png(rgb, path):
    """Bytes, (h, w, 3) rows top first: write_png takes them in [0, 1]."""
    write_png(path, np.asarray(rgb, dtype=np.uint8) / 255.0)


def test07_gui_view_shows_me_ray(gui, figures):
    """The ParaView GUI (bin/meray paraview SCRIPT: the Qt client, its FBO-backed view widget)
    loads the plugin by itself and its own view shows ME-Ray's picture: read from the X server,
    the view equals the VTK module's RenderToImage of the same scene and camera, blended over the
    view's background, within GUI_TOL bytes at every pixel; ParaView printed no OpenGL error.
    (Before the fix the view stayed empty: "RenderTextureInternal ... Invalid operation".)"""
    record = gui.record
    assert record["mapper"] == "ME-Ray" and "ME-Ray" in record["available"]
    frames = gui.settle()
    assert all(f["camera"] == record["camera"] for f in frames), "no frame moved the camera"
    view, _, box = gui.view()
    w, h = record["size"]
    assert view.shape[:2] == (h, w), f"the view on the screen is {view.shape[1]} x {view.shape[0]}, the window {w} x {h}"
    reference = gui_reference(gui, record["camera"])
    err = np.abs(view - reference)
    covered = int((np.abs(reference - np.asarray(GUI_BACKGROUND)).max(axis=-1) > 2).sum())
    save_png(view.astype(np.uint8), OUT / "gui_view.png")
    figures("P GUI view (screen)", f"{w} x {h} px at {box[2]},{box[0]} on the screen, {covered} "
            f"covered: max |screen - VTK module| {err.max():.2f}/255, mean {err.mean():.4f}/255")
    assert covered > 0.2 * w * h, f"the scene must be visible ({covered} covered pixels)"
    assert err.max() <= GUI_TOL, f"max |screen - VTK module| {err.max():.2f}/255; tolerance {GUI_TOL}/255"
    trouble = [line for line in gui.output().splitlines() if GL_TROUBLE.search(line)]
    assert not trouble, "ParaView reported:\n" + "\n".join(trouble[:20])


def test10_gui_drag_then_still_frame(slow_gui, figures):
    """A mouse drag in the view (xdotool, the left button: ParaView rotates the camera): every
    frame that moved the camera came at the reduced sample distance (rays further apart than 1
    px), and once the mouse is released the still frame is full resolution and the screen equals
    the VTK module's picture at the new camera within GUI_TOL bytes, with no OpenGL error."""
    gui = slow_gui
    before = gui.settle()
    _, _, (top, bottom, left, right) = gui.view()
    y, x = (top + bottom) // 2, left + (right - left) // 3
    gui.x.xdotool("mousemove", x, y, "mousedown", "1")
    for step in range(1, 9):
        time.sleep(0.4)
        gui.x.xdotool("mousemove", x + 20 * step, y + 4 * step)
    gui.x.xdotool("mouseup", "1")
    released = time.time()
    # The still frame after the drag takes seconds (more on a loaded machine): wait until the
    # GUI settles on it. On a loaded machine ParaView handles the drag's events late, so a still
    # frame can come between interactive ones: what must hold is the frame it settles on.
    deadline = time.monotonic() + 240
    while True:
        settled = gui.settle()
        if settled[-1]["time"] > released and settled[-1]["sample_distance"] == 1.0:
            break
        assert time.monotonic() < deadline, (
            f"the GUI settled on a frame at {settled[-1]['sample_distance']} px, not a still "
            f"frame after the drag:\n{gui.output()}")
        time.sleep(0.5)
    frames = settled[len(before):]
    moved = [f for prev, f in zip(before[-1:] + frames, frames) if f["camera"] != prev["camera"]]
    spacing = [f["sample_distance"] for f in moved]
    figures("P GUI drag", f"{len(frames)} frames after the drag started, {len(moved)} moved the "
            f"camera, their ray spacing {spacing} px; last frame {frames[-1]['sample_distance'] if frames else None} px")
    assert moved, "the drag did not move the camera"
    assert all(d > 1.0 for d in spacing), f"interactive frames at {spacing} px; expected > 1"
    last = frames[-1]
    assert last["sample_distance"] == 1.0, f"the still frame after the drag: {last['sample_distance']} px"
    assert last["camera"] == moved[-1]["camera"], "the still frame has the drag's last camera"
    view, screen, _ = gui.view()
    reference = gui_reference(gui, last["camera"])
    err = np.abs(view - reference)
    save_png(view.astype(np.uint8), OUT / "gui_view_after_drag.png")
    figures("P GUI after drag (screen)", f"max |screen - VTK module| {err.max():.2f}/255, mean "
            f"{err.mean():.4f}/255")
    assert err.max() <= GUI_TOL, f"after the drag: max |screen - VTK module| {err.max():.2f}/255; tolerance {GUI_TOL}/255"
    trouble = [line for line in gui.output().splitlines() if GL_TROUBLE.search(line)]
    assert not trouble, "ParaView reported:\n" + "\n".join(trouble[:20])


def test11_gui_window_screenshot(gui, figures):
    """The whole ParaView window as a person sees it, made as large as the screen (1600 x 1000),
    its left panels widened (a drag of the splitter) and the Properties panel scrolled to Select
    Mapper and the ME-Ray group: the view, now of another size, still equals the VTK module's
    picture within GUI_TOL. The screen is kept as OUT/paraview_gui.png; with MERAY_UPDATE_DOCS=1
    also as docs/paraview-gui.png, the README's picture."""
    gui.settle()
    found = subprocess.run(["xdotool", "search", "--onlyvisible", "--name", "^ParaView 5"],
                           env=gui.x.env(), capture_output=True, text=True, timeout=60)
    windows = found.stdout.split()
    assert windows, f"no ParaView main window on the screen: {found.stderr}"
    gui.x.xdotool("windowsize", windows[0], 1600, 1000)
    gui.settle(quiet=3.0)
    _, _, (top, bottom, left, right) = gui.view()
    y = (top + bottom) // 2
    # Qt's splitter follows a press and moves with pauses between them, not one burst.
    for command in (["mousemove", left - 8, y], ["mousedown", "1"], ["mousemove", left + 20, y],
                    ["mousemove", left + 100, y], ["mousemove", left + 150, y], ["mouseup", "1"]):
        gui.x.xdotool(*command)
        time.sleep(0.3)
    gui.settle(quiet=3.0)
    _, _, (top, bottom, left, right) = gui.view()
    gui.x.xdotool("mousemove", left // 2, bottom - 150, "click", "5", "click", "5", "click", "5")
    frames = gui.settle(quiet=3.0)
    view, screen, box = gui.view()
    w, h = frames[-1]["size"]
    assert view.shape[:2] == (h, w), f"the view on the screen is {view.shape[1]} x {view.shape[0]}, the window {w} x {h}"
    assert (w, h) != tuple(gui.record["size"]), "the view kept its size: the window did not grow"
    reference = gui_reference(gui, frames[-1]["camera"], [w, h])
    err = np.abs(view - reference)
    save_png(screen, OUT / "paraview_gui.png")
    if os.environ.get("MERAY_UPDATE_DOCS") == "1":
        save_png(screen, SOURCE / "docs" / "paraview-gui.png")
    figures("P GUI window (screen)", f"view {w} x {h} px: max |screen - VTK module| {err.max():.2f}/255")
    assert err.max() <= GUI_TOL, f"max |screen - VTK module| {err.max():.2f}/255; tolerance {GUI_TOL}/255"
    trouble = [line for line in gui.output().splitlines() if GL_TROUBLE.search(line)]
    assert not trouble, "ParaView reported:\n" + "\n".join(trouble[:20])


def test09_file_open_reads_volume_files():
    """File > Open (OpenDataFile) picks the plugin's reader for .off files and reads the mixed
    tetrahedron and hexahedron file exactly as the VTK module's reader does."""
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / "mixed.off"
    path.write_text(
        "OFF\n# scalars: density\n12 2\n"
        "0 0 0 0.5\n1 0 0 1.5\n0 1 0 2.5\n0 0 1 3.5\n"
        "3 0 0 -1\n4 0 0 -2\n4 1 0 -3\n3 1 0 -4\n3 0 1 -5\n4 0 1 -6\n4 1 1 -7\n3 1 1 -8\n"
        "0 1 2 3\n4 5 6 7 8 9 10 11\n")
    result = run(["pvbatch", HERE / "open_off.py", path])
    assert result.returncode == 0, result.stderr[-3000:]
    record = json.loads([line for line in result.stdout.splitlines() if line.startswith("{")][-1])
    reader = meray.vtkMERayOFFReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    assert record["reader"] == "MERayOFFReader"
    assert (record["points"], record["cells"]) == (grid.GetNumberOfPoints(),
                                                   grid.GetNumberOfCells()) == (12, 2)
    assert record["arrays"] == {"density": [-8.0, 3.5]}
