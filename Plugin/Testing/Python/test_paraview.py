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
from pathlib import Path

import numpy as np
import pytest
import vtk
from vtkmodules.util.numpy_support import vtk_to_numpy

import meray

SOURCE = Path(os.environ.get("MERAY_SOURCE_DIR", Path(__file__).resolve().parents[3]))
BUILD = Path(os.environ.get("MERAY_BUILD", SOURCE / "build"))
OUT = Path(os.environ.get("MERAY_TEST_OUTPUT", BUILD / "paraview" / "Testing" / "Temporary"))
HERE = Path(__file__).resolve().parent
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
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["MERAY_BUILD_DIR"] = str(BUILD)
    return subprocess.run(
        [str(SOURCE / "bin" / "meray"), *map(str, args)],
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def scene(name, *extra, ranks=None):
    """Renders paraview_scene.py; returns (image as float bytes, JSON record)."""
    OUT.mkdir(parents=True, exist_ok=True)
    prefix = OUT / name
    np_args = ["--np", ranks] if ranks else []
    result = run(["pvbatch", *np_args, SCENE, "--out", prefix, *extra])
    assert result.returncode == 0, f"pvbatch failed ({result.returncode}):\n{result.stderr[-3000:]}"
    return read_png(prefix.with_suffix(".png")), json.loads(prefix.with_suffix(".json").read_text())


def read_png(path):
    reader = vtk.vtkPNGReader()
    reader.SetFileName(str(path))
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[::-1]
    return pixels[..., :3].astype(np.float64)


def window_bytes(rgba):
    """What the mapper's window shows of a viewport-sized image (as Testing/Python/conftest.py):
    every value rounded to the nearest byte (the mapper uploads each pixel as 2 x 2 texels, so the
    display helper's linear filter returns the pixel's own byte). (h, w, 4) floats in [0, 1]
    -> byte units."""
    return np.floor(np.clip(rgba, 0.0, 1.0) * 255.0 + 0.5)


def vtk_module_render(grid_path, record, integrator=meray.vtkMERayVolumeMapper.PREINTEGRATED_INTEGRATOR):
    """The same scene with the VTK module: same grid, transfer functions, camera and size."""
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(grid_path))
    reader.Update()
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    mapper.SetScalarModeToUsePointFieldData()
    mapper.SelectScalarArray("RTData")
    mapper.SetIntegrator(integrator)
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
    c = record["camera"]
    cam.SetPosition(c["position"])
    cam.SetFocalPoint(c["focal_point"])
    cam.SetViewUp(c["view_up"])
    cam.SetViewAngle(c["view_angle"])
    cam.SetClippingRange(c["clipping_range"])
    w, h = record["size"]
    rgba = vtk.vtkFloatArray()
    assert mapper.RenderToImage(volume, cam, w, h, rgba), mapper.GetLastErrorMessage()
    assert mapper.GetLastLostRayCount() == 0, "lost rays (tolerance 0)"
    image = vtk_to_numpy(rgba).reshape(h, w, 4)[::-1]
    return window_bytes(image)[..., :3]  # over the black background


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
        "MERayImageSampleDistance": 1.0,
        "MERayIntegrator": "Preintegrated",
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
    # ranks rendered with ME-Ray, and their parts together are the whole grid.
    logs = record["timer_logs"]["first"]
    assert sorted(logs) == ["0", "1"], f"timer logs of ranks {sorted(logs)}"
    counts = {}
    for rank, lines in logs.items():
        assert any(line.strip().startswith("ME-Ray rays,") for line in lines), (
            f"rank {rank}: no ME-Ray ray time in its timer log:\n" + "\n".join(lines))
        marks = [m for m in (re.search(r"ME-Ray rank: (\d+) cells, (\d+) rays, peak memory "
                                       r"(\d+) KiB", line) for line in lines) if m]
        assert marks, f"rank {rank}: no ME-Ray rank entry in its timer log"
        counts[rank] = [int(v) for v in marks[-1].groups()]
    cells = [c[0] for c in counts.values()]
    assert sum(cells) == 40000 and min(cells) > 0, f"cells per rank {cells}, not 40,000 split"
    assert all(c[1] > 0 and c[2] > 0 for c in counts.values()), f"rays, peak KiB: {counts}"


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


def test07_gui_renders_like_pvbatch(serial):
    """The ParaView GUI (bin/meray paraview SCRIPT, under Xvfb without DISPLAY) loads the plugin by
    itself and renders the scene in its own view with ME-Ray: the screenshot equals the VTK
    module's image within WINDOW_TOL bytes."""
    image, _ = serial
    env_args = f"--out {OUT / 'gui'} --gui"
    os.environ["MERAY_SCENE_ARGS"] = env_args
    try:
        result = run(["paraview", SCENE], timeout=300)
    finally:
        del os.environ["MERAY_SCENE_ARGS"]
    assert result.returncode == 0, f"paraview failed ({result.returncode}):\n{result.stderr[-3000:]}"
    gui = read_png(OUT / "gui.png")
    record = json.loads((OUT / "gui.json").read_text())
    assert record["mapper"] == "ME-Ray" and "ME-Ray" in record["available"]
    err = np.abs(gui - vtk_module_render(OUT / "serial.vtu", record))
    assert err.max() <= WINDOW_TOL, f"max |GUI - VTK module| {err.max():.2f}/255; tolerance {WINDOW_TOL}/255"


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
