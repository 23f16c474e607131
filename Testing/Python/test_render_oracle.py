"""Render() held to the exact oracle: every pixel of the images users get, judged by the exact
inside length of its ray.

The path users take (``meray.render_array(..., path_length=True)``, i.e. RenderToImage, and a
real vtkRenderWindow) renders each stress scene; the CGAL oracle (``TestDefectOracle``, via
``oracle_scenes``) gives the exact inside length L of every pixel's ray for the very view the
mapper builds. Per pixel (``oracle_scenes.judge``):

* a ray the oracle says is inside for L > 0 must have a meray path length within
  ``TOLERANCE`` x the scene diagonal of L (plus float32 rounding of the output);
* such a pixel where meray produced nothing (path length 0) is counted as MISSING, from the
  oracle alone, independently of the mapper's own lost- and missing-ray counts (a ray that
  never starts is not "lost"; the mapper's missing count, asserted 0 too, is its own check);
* rays within boundary face planes accept any of the oracle's consistent answers.

Homogeneous medium (constant attenuation sigma, white): a pixel's premultiplied colour and
opacity are 1 - exp(-sigma L) exactly, so the colour is checked against the exact L too.

TOLERANCE: meray's lengths are sums of double depth differences, each off by a few units in
the last place of the coordinates (~1e-16 of the extent) times the conditioning of the face
it crosses; 1e-9 of the diagonal leaves a factor ~1e6 for ill-conditioned faces and extreme
zooms, while a dropped, doubled or wrong cell changes L by far more in every scene here (the
flat 1e-13 layers of the random scenes excepted, where a wrong cell does not change the
picture either).

Scenes: the literal cases of issue 14 (``meray.data.rt_analytic(2)``: 2^3 cubes of 5 tets,
[-1, 1]^3) -- extreme parallel and perspective zooms into a boundary face, eyes 1e-3 ... 1e-12
in front of a boundary face, a vertex and an edge of the face z = -1, eyes inside a cell,
cameras looking exactly along boundary faces, 9 and 20 unconnected copies of one cube in the
same place -- and seeded random scenes in the manner of the C++ fuzzer (TestRobustness.cxx:
5/6-tet grids, jittered, misoriented, squashed layers and needles, split into unconnected
parts, a TetGen mesh with cavities, voxels, every linear cell type with curved hexahedron
faces; random rotations, perspective eyes outside and inside, exact axis views with rays on
the vertex lattice).
"""

import os
import subprocess
import tempfile

import numpy as np
import pytest

import meray
import oracle_scenes
import render_oracle_scenes as scenes
from render_oracle_scenes import (  # TOLERANCE: see the module docstring
    SCENES,
    TOLERANCE,
    VTK_TOLERANCE,
    WALKS,
    copies,
    eye_camera,
    homogeneous_property,
    make_mapper,
    points_and_tets,
    rt2,
    tet_grid,
    zoom_camera,
)

# Opacity and colour against 1 - exp(-sigma L): the linear integrator is exact to ~1e-12 per
# piece, the output is float32 (2^-24 relative), so 1e-6 leaves room for a few dozen pieces.
COLOUR_TOLERANCE = 1e-6

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def scene(name):
    """render_oracle_scenes.scene, failing (not erroring) without the oracle tool."""
    if oracle_scenes.tool_path() is None:
        pytest.fail("TestDefectOracle is not built (configure with CGAL): no exact oracle")
    return scenes.scene(name)


def colour_error(rgba, exact, sigma, known):
    """Largest |channel - (1 - exp(-sigma L))| over the pixels with an exact length, taking
    for each pixel the closest of the oracle's answers."""
    errors = []
    for k in range(3):
        alpha = oracle_scenes.homogeneous_alpha(np.nan_to_num(exact[..., k]), sigma)
        errors.append(np.abs(rgba.astype(np.float64) - alpha[..., None]).max(axis=-1))
    err = np.minimum(np.minimum(errors[0], errors[1]), errors[2])
    return float(err[known].max()) if known.any() else 0.0


def test00_judge_counts_each_kind_of_pixel():
    """The judgement itself, on literal lengths: one pixel of each verdict (tolerance 1e-9)."""
    nan = float("nan")
    exact = np.array([[[2.0, 2.0, 2.0],   # covered, right
                       [2.0, 2.0, 2.0],   # covered, meray 0: MISSING
                       [2.0, 2.0, 2.0],   # covered, wrong length
                       [0.0, 0.0, 0.0]],  # blank, meray > 0: spurious
                      [[0.0, 0.0, 3.0],   # grazing: 0 or 3, meray 3: right
                       [0.0, 0.0, 3.0],   # grazing, meray 1.5: wrong
                       [nan, nan, nan],   # no exact length: left out
                       [2.0, 2.0, 2.0]]])  # covered, meray NaN: wrong
    length = np.array([[2.0 + 1e-10, 0.0, 2.0 + 1e-6, 1e-3],
                       [3.0, 1.5, 0.0, nan]], dtype=np.float32)
    j = oracle_scenes.judge(exact, length, 1e-9)
    assert (j.covered, j.missing, j.wrong, j.spurious, j.ambiguous, j.unbalanced) == \
        (4, 1, 3, 1, 2, 1), j.summary()
    assert j.missing_mask[0, 1] and j.spurious_mask[0, 3]
    assert j.wrong_mask[0, 2] and j.wrong_mask[1, 1] and j.wrong_mask[1, 3]


# ---------------------------------------------------------------------------------------------
# 1. RenderToImage (meray.render_array) against the oracle, every pixel
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("walk", WALKS)
@pytest.mark.parametrize("mode", ["ME", "EME"])
@pytest.mark.parametrize("name", list(SCENES))
def test01_render_to_image_matches_oracle(figures, name, mode, walk):
    grid, camera, w, h, offset, sigma, exact, unbalanced, what = scene(name)
    diag = oracle_scenes.diagonal(grid.GetBounds())
    m = make_mapper(grid, mode, offset, walk)
    volume = meray.make_volume(m, homogeneous_property(grid, sigma))
    rgba, length = meray.render_array(m, volume, camera, w, h, path_length=True)
    j = oracle_scenes.judge(exact, length, TOLERANCE * diag)
    lost, counted_missing = m.GetLastLostRayCount(), m.GetLastMissingRayCount()
    col = colour_error(rgba, exact, sigma, j.known_mask)
    figures(f"oracle {name} {mode} {walk}",
            f"{what}: {j.summary()}; meray rays {m.GetLastRayCount()}, lost {lost}, missing "
            f"{counted_missing}, colour error {col:.2g}, walk {m.GetLastWalkPath()}")
    if walk == "scalar":
        assert m.GetLastWalkPath() == "scalar"
    assert j.covered > 0, f"{name}: the oracle sees no covered pixel (scene framing)"
    assert unbalanced == 0, f"{name}: {unbalanced} rays with no exact length (invalid mesh)"
    assert j.missing == 0, (
        f"{name} {mode}: {j.missing} of {j.covered} covered pixels MISSING (the oracle says "
        f"covered, meray produced no segment; meray counted {lost} lost); tolerance 0")
    assert j.wrong == 0 and j.spurious == 0, (
        f"{name} {mode}: {j.wrong} pixels with a wrong path length and {j.spurious} with a "
        f"path where the oracle has none (max error {j.max_error:.3g}, tolerance "
        f"{TOLERANCE:g} x diagonal {diag:.3g} + float32 rounding)")
    assert lost == 0, f"{name} {mode}: {lost} lost rays; tolerance 0"
    assert counted_missing == 0, f"{name} {mode}: the mapper counted {counted_missing} missing rays"
    assert col <= COLOUR_TOLERANCE, (
        f"{name} {mode}: colour/opacity differ from 1 - exp(-sigma L) by {col:.3g}; tolerance "
        f"{COLOUR_TOLERANCE:g}")


@pytest.mark.parametrize("walk", WALKS)
@pytest.mark.parametrize("distance", [1e-6, 1e-7])
def test02_eye_before_face_1024(distance, walk):
    """The issue's literal cases at their size: eye 1e-6 and 1e-7 in front of the face z = -1,
    1024^2 (at 64^2 the 1e-7 eye still renders). Judged by the exact boundary projection
    instead of the oracle (whose 1M rays take minutes here): the eye at (0.3, 0.2, -1 - d)
    looks along +z with a 30-degree view angle, so every ray enters through the face z = -1
    near (0.3, 0.2) and leaves through z = +1 within |x|, |y| < 0.84, i.e. L = (t1 - t0) |D|
    for D = (X, Y, 1) and t0, t1 the view depths of the two faces; each pixel is covered."""
    grid = rt2()
    camera = eye_camera("face", distance)
    size = 1024
    view = oracle_scenes.view_of(grid, camera, size, size, 0.5)
    m = make_mapper(grid, "EME", 0.5, walk)
    volume = meray.make_volume(m, homogeneous_property(grid, 0.25))
    _, length = meray.render_array(m, volume, camera, size, size, path_length=True)
    mat = view.matrix
    t0 = mat[8] * 0.3 + mat[9] * 0.2 + mat[10] * -1.0 + mat[11]
    t1 = mat[8] * 0.3 + mat[9] * 0.2 + mat[10] * 1.0 + mat[11]
    x = view.x0 + (np.arange(size) + view.offset) * view.dx
    y = view.y0 + (np.arange(size) + view.offset) * view.dy
    # The exit point on z = +1 is (0.3, 0.2) + (X, Y) t1 up to signs: inside the face.
    assert max(abs(x[0]), abs(x[-1])) * t1 < 0.7 and max(abs(y[0]), abs(y[-1])) * t1 < 0.8
    X, Y = np.meshgrid(x, y)
    exact = ((t1 - t0) * np.sqrt(X * X + Y * Y + 1.0))[::-1]
    stacked = np.repeat(exact[..., None], 3, axis=-1)
    j = oracle_scenes.judge(stacked, length, TOLERANCE * oracle_scenes.diagonal(grid.GetBounds()))
    assert j.covered == size * size
    assert j.missing == 0, (
        f"eye {distance:g} before the face, {size}^2: {j.missing} of {j.covered} pixels MISSING "
        f"(meray rays {m.GetLastRayCount()}, lost {m.GetLastLostRayCount()}); tolerance 0")
    assert j.wrong == 0, f"{j.wrong} wrong path lengths (max error {j.max_error:.3g})"
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0


# ---------------------------------------------------------------------------------------------
# 2. A real vtkRenderWindow against the oracle
# ---------------------------------------------------------------------------------------------

# name -> (mesh factory, camera factory, RayOffset), rendered at WINDOW_SIZE^2
WINDOW_SCENES = {
    "oblique": (lambda: rt2(), lambda: meray.fit_camera(rt2().GetBounds(), azimuth=30,
                                                        elevation=20), 0.5),
    "parallel-zoom-7e8": (lambda: rt2(), lambda: zoom_camera(True, 7e8), 0.5),
    "eye-1e-9-before-face": (lambda: rt2(), lambda: eye_camera("face", 1e-9), 0.5),
    "copies-9": (lambda: copies(9), lambda: meray.fit_camera((0, 1, 0, 1, 0, 1), azimuth=30,
                                                             elevation=20, parallel=True), 0.5),
}
WINDOW_SIZE = 64
# meray's window shows the float image rounded to bytes (tools.window_bytes; test_window_display
# holds it to 0.5/255): a value within the walk's rounding of a half byte may round the other
# way, 1/255. (VTK's mappers' windows are resampled by the display helper: tools.display_resample.)
WINDOW_TOLERANCE = 1.0 / 255.0


def window_models(tools, exact, sigma, display=None):
    """The exact window image for the oracle's smallest and largest lengths (they differ for
    rays within boundary face planes): per pixel and channel, the range a right image is in.
    ``display``: what the window does to an image (default meray's, ``tools.window_bytes``)."""
    display = display or tools.window_bytes
    models = [display(np.repeat(
        oracle_scenes.homogeneous_alpha(exact[..., k], sigma)[..., None], 4, axis=-1))
        for k in (1, 2)]
    return np.minimum(models[0], models[1]), np.maximum(models[0], models[1])


def deviation(image, model_lo, model_hi):
    """Per pixel: how far the image lies outside [model_lo, model_hi] (largest over channels)."""
    return np.maximum((model_lo - image).max(axis=-1), (image - model_hi).max(axis=-1))


@pytest.mark.parametrize("walk", WALKS)
@pytest.mark.parametrize("name", list(WINDOW_SCENES))
def test03_render_window_matches_oracle(tools, figures, name, walk):
    mesh, cam, offset = WINDOW_SCENES[name]
    grid, camera = mesh(), cam()
    if oracle_scenes.tool_path() is None:
        pytest.fail("TestDefectOracle is not built (configure with CGAL): no exact oracle")
    size = WINDOW_SIZE
    with tempfile.TemporaryDirectory(prefix="meray-oracle-") as work:
        exact, unbalanced = oracle_scenes.exact_lengths(grid, camera, size, size, offset, work)
    assert unbalanced == 0
    sigma = 1.0 / max(oracle_scenes.diagonal(grid.GetBounds()), float(exact[..., 2].max()))
    m = make_mapper(grid, "EME", offset, walk)
    m.SetAutoAdjustSampleDistances(0)
    m.SetImageSampleDistance(1.0)
    win = tools.Window(size)
    win.add_volume(m, homogeneous_property(grid, sigma))
    try:
        image = win.render(camera)
    finally:
        win.close()
    model_lo, model_hi = window_models(tools, exact, sigma)
    diff = deviation(image, model_lo, model_hi)
    missing = (model_lo.max(axis=-1) > WINDOW_TOLERANCE) & (image.max(axis=-1) == 0.0)
    wrong = diff > WINDOW_TOLERANCE
    covered = int((model_lo.max(axis=-1) > WINDOW_TOLERANCE).sum())
    figures(f"oracle window {name} {walk}",
            f"{size}^2: covered {covered}, MISSING {int(missing.sum())}, off by > 1/255 "
            f"{int(wrong.sum())}, max {diff.max() * 255:.2f}/255; meray rays "
            f"{m.GetLastRayCount()}, lost {m.GetLastLostRayCount()}")
    assert covered > 0, "scene framing: the oracle must see covered pixels"
    assert int(missing.sum()) == 0, (
        f"window {name}: {int(missing.sum())} of {covered} covered pixels MISSING (black where "
        f"the exact image is not; meray counted {m.GetLastLostRayCount()} lost); tolerance 0")
    assert int(wrong.sum()) == 0, (
        f"window {name}: {int(wrong.sum())} pixels differ from the exact image by more than "
        f"1/255 (max {diff.max() * 255:.2f}/255)")
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0


# ---------------------------------------------------------------------------------------------
# 3. The command line on a grid with coordinates ~1e200
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("scale", [1e100, 1e200])
def test04_cli_huge_coordinates_one_line_error(tmp_path, scale):
    """`meray render` on a grid with coordinates ~1e200 (the bounds' squares overflow): one line
    on stderr naming the problem, exit status 1, no traceback (today: OverflowError)."""
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    pts, tets = points_and_tets(rt2())
    grid = tet_grid(pts * scale, tets)
    path = tmp_path / "huge.vtu"
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(grid)
    assert writer.Write() == 1
    env = dict(os.environ)
    if os.environ.get("MERAY_BUILD"):
        env["MERAY_BUILD_DIR"] = os.environ["MERAY_BUILD"]
    result = subprocess.run(["env", "-u", "DISPLAY", os.path.join(ROOT, "bin", "meray"), "render",
                             str(path), "--size", "32x32", "-o", str(tmp_path / "huge.png")],
                            env=env, capture_output=True, text=True, timeout=300)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert "Traceback" not in result.stderr + result.stdout, result.stderr[-2000:]
    assert result.returncode == 1, (result.returncode, result.stderr[-2000:])
    assert len(lines) == 1 and "error" in lines[0], result.stderr
    assert "rescale the data" in lines[0], lines[0]


# ---------------------------------------------------------------------------------------------
# 4. VTK's Bunyk ray caster: whose fault is each failing pixel?
# ---------------------------------------------------------------------------------------------

BUNYK_SIZE = 256
# VTK's faulty pixels at VTK_TOLERANCE (why 3/255: render_oracle_scenes), measured on commit a4403d0 (Debian 12, VTK 9.1, Mesa
# under Xvfb); the range allows for another OpenGL implementation's filtering.
BUNYK_MEASURED = {"parallel": 108, "perspective": 123}
BUNYK_RANGE = (0.8, 1.25)


@pytest.mark.parametrize("projection", ["parallel", "perspective"])
def test05_bunyk_failures_decided_by_oracle(rt20, tools, figures, projection):
    """rt20 (40,000 tets), homogeneous, oblique views of test_image_agreement at 256^2 in a
    window: VTK's Bunyk ray caster (linear integrator, as test_image_agreement) and meray
    (RayOffset 0: VTK's rays pass through pixel corners) against the exact window image of each,
    1 - exp(-sigma L) for the oracle's L (any of its answers for rays in boundary face planes)
    as the display helper shows VTK's image (display_resample) and as meray's window shows its
    own (window_bytes). A pixel is VTK's fault when VTK is off the exact image by more than
    VTK_TOLERANCE, meray's when meray is off by more than 1/255: there must be VTK faults
    (its known count) and no meray fault at all."""
    from vtkmodules.vtkRenderingVolume import (
        vtkUnstructuredGridLinearRayIntegrator,
        vtkUnstructuredGridVolumeRayCastMapper,
    )

    if oracle_scenes.tool_path() is None:
        pytest.fail("TestDefectOracle is not built (configure with CGAL): no exact oracle")
    grid = rt20
    bounds = grid.GetBounds()
    sigma = 1.0 / oracle_scenes.diagonal(bounds)
    prop = homogeneous_property(grid, sigma)
    view = {"parallel": (35.0, 25.0), "perspective": (-40.0, 20.0)}[projection]
    camera = tools.camera(bounds, *view, projection == "parallel", zoom=1.2)
    size = BUNYK_SIZE
    with tempfile.TemporaryDirectory(prefix="meray-oracle-") as work:
        exact, unbalanced = oracle_scenes.exact_lengths(grid, camera, size, size, 0.0, work)
    assert unbalanced == 0
    model_lo, model_hi = window_models(tools, exact, sigma, tools.display_resample)
    our_lo, our_hi = window_models(tools, exact, sigma)

    vtk_mapper = vtkUnstructuredGridVolumeRayCastMapper()
    vtk_mapper.SetInputData(grid)
    vtk_mapper.SetRayIntegrator(vtkUnstructuredGridLinearRayIntegrator())
    vtk_mapper.AutoAdjustSampleDistancesOff()
    vtk_mapper.SetImageSampleDistance(1.0)
    vtk_image, win = tools.render_in_window(vtk_mapper, prop, camera, size)
    win.close()
    ours = make_mapper(grid, "EME", 0.0)
    ours.SetAutoAdjustSampleDistances(0)
    ours.SetImageSampleDistance(1.0)
    our_image, win = tools.render_in_window(ours, prop, camera, size)
    win.close()

    covered = model_hi.max(axis=-1) > 0
    vtk_dev = deviation(vtk_image, model_lo, model_hi)
    our_dev = deviation(our_image, our_lo, our_hi)
    vtk_fault = vtk_dev > VTK_TOLERANCE
    our_fault = our_dev > WINDOW_TOLERANCE
    vtk_darker = vtk_fault & ((vtk_image - model_lo).max(axis=-1) < 0)
    n_vtk, n_ours = int(vtk_fault.sum()), int(our_fault.sum())
    figures(f"oracle Bunyk rt20 {projection}",
            f"{size}^2: covered {int(covered.sum())}, VTK's fault {n_vtk} ({int(vtk_darker.sum())} "
            f"darker, {int((vtk_fault & ~vtk_darker).sum())} brighter; > 2/255: "
            f"{int((vtk_dev > 2 / 255).sum())}, > 4/255: {int((vtk_dev > 4 / 255).sum())}), "
            f"meray's fault {n_ours} (max {our_dev.max() * 255:.2f}/255); meray lost "
            f"{ours.GetLastLostRayCount()}")
    assert int(covered.sum()) > 15000, "scene framing"
    assert ours.GetLastLostRayCount() == 0 and ours.GetLastMissingRayCount() == 0
    assert n_ours == 0, (
        f"{n_ours} meray window pixels off the exact image by more than 1/255 (max "
        f"{our_dev.max() * 255:.2f}/255); tolerance 0")
    known = BUNYK_MEASURED[projection]
    assert BUNYK_RANGE[0] * known <= n_vtk <= BUNYK_RANGE[1] * known, (
        f"VTK's fault at {n_vtk} pixels; measured {known}, tolerance {BUNYK_RANGE} x that")


@pytest.mark.parametrize("walk", WALKS)
@pytest.mark.parametrize("parallel", [False, True], ids=["perspective", "parallel"])
def test_far_mesh_exact_by_the_oracle(tmp_path, walk, parallel):
    """rt_analytic(3) on the unit box at 1e15: the oracle takes the mapper's own view, points
    relative to the mesh's centre as the renderer holds them (their differences exact there),
    and finds every path exact. (The view the tests rebuilt in Python had no such origin: the
    view transform's ~1e15-sized products carry ~0.1 of rounding.)"""
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkRenderingCore import vtkCamera

    grid = meray.data.rt_analytic(3)
    xyz = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64) / 3.0 + 0.5 + 1e15
    points = vtkPoints()
    points.SetDataTypeToDouble()
    points.SetData(numpy_to_vtk(xyz, deep=True))
    grid.SetPoints(points)
    centre = 1e15 + 0.5
    camera = vtkCamera()
    camera.SetFocalPoint(centre, centre, centre)
    camera.SetPosition(centre + 2.5, centre + 1.5, centre + 3.5)
    camera.SetViewUp(0.0, 1.0, 0.0)
    camera.SetParallelProjection(parallel)
    camera.SetParallelScale(1.0)
    camera.SetClippingRange(0.1, 20.0)
    m = make_mapper(grid, "EME", 0.5, walk)
    volume = meray.make_volume(m, homogeneous_property(grid, 0.5))
    _, length = meray.render_array(m, volume, camera, 96, 96, path_length=True)
    view = oracle_scenes.view_of(grid, camera, 96, 96, 0.5)
    assert view.origin[0] > 0.9e15  # the renderer took the points relative to the centre
    exact, unbalanced = oracle_scenes.exact_lengths(grid, camera, 96, 96, 0.5, str(tmp_path))
    j = oracle_scenes.judge(exact, length, 1e-9 * oracle_scenes.diagonal((0, 1, 0, 1, 0, 1)))
    assert j.covered > 2000 and unbalanced == 0 and j.wrong == 0 and j.missing == 0, j.summary()
