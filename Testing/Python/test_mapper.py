"""vtkMERayVolumeMapper behaviour: ME = EME, thread independence, real meshes without lost rays,
clear errors on bad input, state reuse between frames, memory per tetrahedron, opaque geometry
in the z-buffer, coarser image sample distances.

Window-less images come from meray.render_array: (h, w, 4) float32 premultiplied RGBA, rows
top first. Window images are read back with vtkWindowToImageFilter (bytes / 255).
"""

import os
import subprocess
import sys
import time

import numpy as np
import pytest

import meray
from conftest import tet_grid
from meray.options import MODES
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand, vtkPoints, vtkStringArray
from vtkmodules.vtkCommonDataModel import (
    VTK_TRIANGLE,
    vtkCellArray,
    vtkImageData,
    vtkUnstructuredGrid,
)
from vtkmodules.vtkFiltersSources import vtkPlaneSource
from vtkmodules.vtkRenderingCore import vtkActor, vtkCamera, vtkPolyDataMapper

SIZE = 256


# ---------------------------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------------------------


def mapper_for(grid, mode="ME", threads=0, cell_array=None):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetMode(MODES[mode])
    m.SetNumberOfThreads(threads)
    if cell_array:
        m.SetScalarModeToUseCellFieldData()
        m.SelectScalarArray(cell_array)
    return m


def scalar_range(grid, cell_array=None):
    if cell_array:
        return grid.GetCellData().GetArray(cell_array).GetRange()
    return grid.GetScalarRange()


def scene_property(tools, grid, cell_array=None, opacity=1.0, fraction=0.1):
    """Colour ramp + 2-point opacity ramp; unit distance = ``fraction`` of the diagonal."""
    return tools.make_property(scalar_range(grid, cell_array), opacity,
                               fraction * tools.diagonal(grid.GetBounds()))


def copy_grid(grid):
    out = vtkUnstructuredGrid()
    out.DeepCopy(grid)
    return out


def box_mesh(cells, bounds, value=1.0):
    """A tetrahedralised box (cells^3 voxels) with a constant point scalar ``value``."""
    image = vtkImageData()
    image.SetDimensions(cells + 1, cells + 1, cells + 1)
    image.SetOrigin(bounds[0], bounds[2], bounds[4])
    image.SetSpacing((bounds[1] - bounds[0]) / cells, (bounds[3] - bounds[2]) / cells,
                     (bounds[5] - bounds[4]) / cells)
    values = numpy_to_vtk(np.full((cells + 1) ** 3, value, dtype=np.float32), deep=True)
    values.SetName("value")
    image.GetPointData().SetScalars(values)
    return meray.data.tetrahedralise(image)


def render(m, prop, cam, width=SIZE, height=None, **kw):
    vol = meray.make_volume(m, prop)
    return meray.render_array(m, vol, cam, width, width if height is None else height, **kw)


def n_covered(image):
    return int((image.max(axis=-1) > 0).sum())


# ---------------------------------------------------------------------------------------------
# B. ME = EME
# ---------------------------------------------------------------------------------------------

MESHES = ["combustion", "limb"]
PROJECTIONS = ["parallel", "perspective"]
VIEWS = {"parallel": (35.0, 25.0), "perspective": (-40.0, 20.0)}


@pytest.mark.parametrize("projection", PROJECTIONS)
@pytest.mark.parametrize("mesh", MESHES)
def test01_me_equals_eme(request, tools, figures, mesh, projection):
    grid = request.getfixturevalue(mesh)
    prop = scene_property(tools, grid)
    cam = tools.camera(grid.GetBounds(), *VIEWS[projection], projection == "parallel", zoom=1.2)
    images, seconds = {}, {}
    for mode in ("ME", "EME"):
        m = mapper_for(grid, mode)
        t0 = time.perf_counter()
        images[mode] = render(m, prop, cam)
        seconds[mode] = time.perf_counter() - t0
        assert m.GetLastLostRayCount() == 0, f"{mode} lost {m.GetLastLostRayCount()} rays (tolerance 0)"
        assert m.GetLastMissingRayCount() == 0, f"missing {m.GetLastMissingRayCount()}; tolerance 0"
    diff = float(np.abs(images["ME"] - images["EME"]).max())
    figures(f"B ME vs EME {mesh} {projection}",
            f"max |ME-EME| {diff:.3g}, covered {n_covered(images['ME'])}, first frame "
            f"ME {seconds['ME']:.2f} s, EME {seconds['EME']:.2f} s at {SIZE}^2")
    assert n_covered(images["ME"]) > 10000, "the view must cover > 10000 pixels"
    assert diff <= 1e-6, f"max |ME - EME| = {diff:.3g}; tolerance 1e-6"


# ---------------------------------------------------------------------------------------------
# C. 1 thread = 2 threads
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["ME", "EME"])
@pytest.mark.parametrize("mesh", MESHES)
def test02_one_thread_equals_two_threads(request, tools, mesh, mode):
    grid = request.getfixturevalue(mesh)
    prop = scene_property(tools, grid)
    cam = tools.camera(grid.GetBounds(), 35.0, 25.0, False, zoom=1.2)
    one = render(mapper_for(grid, mode, threads=1), prop, cam)
    two = render(mapper_for(grid, mode, threads=2), prop, cam)
    assert n_covered(one) > 10000, "the view must cover > 10000 pixels"
    assert np.array_equal(one, two), (
        f"{mode}: 1 and 2 threads differ (max {np.abs(one - two).max():.3g}); tolerance: bit-identical")


# ---------------------------------------------------------------------------------------------
# D. Real meshes: no lost rays, sensible coverage
# ---------------------------------------------------------------------------------------------

# (mesh, cell array selected by name or None for the default active scalars, projection,
#  lower bound on covered pixels at 256^2 and zoom 1.2: measured minus ~10 %)
REAL_CASES = [
    ("combustion", None, "parallel", 24000),    # measured 27,007
    ("combustion", None, "perspective", 29000),  # measured 32,667
    ("limb", "chem_0", "parallel", 29000),       # measured 32,142
    ("limb", "chem_0", "perspective", 15000),    # measured 16,719
    ("limb", None, "parallel", 29000),
    ("limb", None, "perspective", 15000),
]


@pytest.mark.parametrize("mesh,array,projection,min_covered", REAL_CASES,
                         ids=[f"{c[0]}-{c[1] or 'default'}-{c[2]}" for c in REAL_CASES])
def test03_real_meshes_no_lost_rays(request, tools, figures, mesh, array, projection, min_covered):
    grid = request.getfixturevalue(mesh)
    prop = scene_property(tools, grid, cell_array=array)
    cam = tools.camera(grid.GetBounds(), *VIEWS[projection], projection == "parallel", zoom=1.2)
    m = mapper_for(grid, "ME", cell_array=array)
    image = render(m, prop, cam)
    cov = n_covered(image)
    figures(f"D {mesh} scalars={array or 'default'} {projection}",
            f"covered {cov}, rays {m.GetLastRayCount()}, entries {m.GetLastEntryCount()}, "
            f"steps {m.GetLastStepCount()}, lost {m.GetLastLostRayCount()}, exact predicates "
            f"{m.GetLastExactPredicateCount()}/{m.GetLastPredicateCount()}, "
            f"{m.GetLastRenderSeconds():.2f} s")
    assert m.GetLastLostRayCount() == 0, f"lost rays {m.GetLastLostRayCount()}; tolerance 0"
    assert m.GetLastMissingRayCount() == 0, f"missing {m.GetLastMissingRayCount()}; tolerance 0"
    assert cov >= min_covered, f"covered pixels {cov} >= {min_covered} (measured value - 10 %)"
    assert float(image[..., 3].max()) > 0.2, "some pixel must reach alpha > 0.2 (a visible image)"


def test04_limb_cell_array_by_name_equals_default(limb, tools):
    """chem_0 is also the limb's active cell scalars: selecting it by name gives the same image."""
    prop = scene_property(tools, limb, cell_array="chem_0")
    cam = tools.camera(limb.GetBounds(), 35.0, 25.0, True, zoom=1.2)
    by_name = render(mapper_for(limb, cell_array="chem_0"), prop, cam)
    default = render(mapper_for(limb), prop, cam)
    assert np.array_equal(by_name, default), "by-name and default scalars: tolerance bit-identical"


# ---------------------------------------------------------------------------------------------
# E. Bad input: a clear MERayError, no crash
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def small_grid():
    """A valid 320-tet analytic grid (4^3 cells) used as the base of the bad inputs."""
    return meray.data.rt_analytic(4)


def _empty(small_grid, hexahedra):
    return vtkUnstructuredGrid(), None


def _no_scalars(small_grid, hexahedra):
    g = copy_grid(small_grid)
    while g.GetPointData().GetNumberOfArrays():
        g.GetPointData().RemoveArray(0)
    while g.GetCellData().GetNumberOfArrays():
        g.GetCellData().RemoveArray(0)
    return g, None


def _string_array(small_grid, hexahedra):
    g = copy_grid(small_grid)
    labels = vtkStringArray()
    labels.SetName("labels")
    for i in range(g.GetNumberOfPoints()):
        labels.InsertNextValue(f"p{i}")
    g.GetPointData().AddArray(labels)

    def configure(m):
        m.SetScalarModeToUsePointFieldData()
        m.SelectScalarArray("labels")

    return g, configure


def _missing_array(small_grid, hexahedra):
    def configure(m):
        m.SetScalarModeToUsePointFieldData()
        m.SelectScalarArray("no_such_array")

    return copy_grid(small_grid), configure


def _nan_scalars(small_grid, hexahedra):
    g = copy_grid(small_grid)
    g.GetPointData().GetScalars().SetValue(7, float("nan"))
    return g, None


def _nan_points(small_grid, hexahedra):
    g = copy_grid(small_grid)
    g.GetPoints().SetPoint(5, float("nan"), 0.0, 0.0)
    return g, None


def _lagrange(small_grid, hexahedra):
    # The analytic grid with a Lagrange tetrahedron of 11 nodes appended, which fits no order
    # (Lagrange cells of a valid count render: test_lagrange_cells): refused, not left out.
    g = copy_grid(small_grid)
    g.InsertNextCell(71, 11, list(range(11)))  # VTK_LAGRANGE_TETRAHEDRON
    return g, None


def _only_2d(small_grid, hexahedra):
    # Only a triangle: nothing three-dimensional to render.
    g = copy_grid(small_grid)
    g.SetCells(VTK_TRIANGLE, vtkCellArray())
    g.InsertNextCell(VTK_TRIANGLE, 3, [0, 1, 2])
    return g, None


def _non_manifold(small_grid, hexahedra):
    # Triangle (0, 1, 2) is a face of three tetrahedra (apexes 3, 4, 5).
    points = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0.2, 0.2, 1), (0.2, 0.2, -1), (0.3, 0.3, 2)]
    return tet_grid(points, [(0, 1, 2, 3), (0, 1, 2, 4), (0, 1, 2, 5)], range(6)), None


def _zero_unit_distance(small_grid, hexahedra):
    def configure(m, prop):
        prop.SetScalarOpacityUnitDistance(0.0)

    return copy_grid(small_grid), configure


# name, grid builder, substrings the error message must contain, image width
BAD_INPUTS = [
    ("empty_grid", _empty, ["empty"], SIZE),
    ("no_scalars", _no_scalars, ["no numeric scalars"], SIZE),
    ("string_array", _string_array, ["'labels'", "not numeric"], SIZE),
    ("missing_array", _missing_array, ["'no_such_array'", "missing"], SIZE),
    ("nan_scalars", _nan_scalars, ["NaN"], SIZE),
    ("nan_points", _nan_points, ["NaN", "point coordinates"], SIZE),
    ("lagrange_cell", _lagrange, ["(a vtkLagrangeTetra) has 11 points, which fit no order"], SIZE),
    ("only_2d_cells", _only_2d, ["no 3D cells"], SIZE),
    ("non_manifold_face", _non_manifold, ["non-manifold face", "more than two cells"], SIZE),
    ("zero_unit_distance", _zero_unit_distance, ["ScalarOpacityUnitDistance must be positive"], SIZE),
    ("zero_image_size", lambda s, h: (copy_grid(s), None), ["image size"], 0),
]


def _bad_setup(case, small_grid, hexahedra, tools):
    name, build, expected, width = case
    grid, configure = build(small_grid, hexahedra)
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    prop = tools.make_property((37.0, 277.0), 1.0, 5.0)
    if configure is not None:
        if configure.__code__.co_argcount == 2:
            configure(m, prop)
        else:
            configure(m)
    cam = tools.camera(small_grid.GetBounds(), 35.0, 25.0, False)
    return grid, m, prop, cam, expected, width


@pytest.mark.parametrize("case", BAD_INPUTS, ids=[c[0] for c in BAD_INPUTS])
def test05_bad_input_raises_clear_error(small_grid, hexahedra, tools, figures, case):
    grid, m, prop, cam, expected, width = _bad_setup(case, small_grid, hexahedra, tools)
    errors = tools.ErrorCollector(m)  # keeps vtkErrorMacro off stderr and records it
    try:
        with pytest.raises(meray.MERayError) as info:
            render(m, prop, cam, width, max(width, 1) if width else 0)
    finally:
        errors.close()
    message = str(info.value)
    figures(f"E {case[0]}", message)
    for text in expected:
        assert text in message, f"error message {message!r} must contain {text!r}"
    assert m.GetLastErrorMessage() == message, "GetLastErrorMessage() must hold the same message"
    assert errors.messages and any(expected[0] in e for e in errors.messages), (
        f"a VTK ErrorEvent with the message must be emitted, got {errors.messages}")


def test06_mapper_recovers_after_bad_input(small_grid, tools):
    """An error leaves the mapper usable: fixing the input renders normally."""
    g = copy_grid(small_grid)
    g.GetPointData().GetScalars().SetValue(7, float("nan"))
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(g)
    prop = tools.make_property(small_grid.GetScalarRange(), 1.0, 5.0)
    cam = tools.camera(small_grid.GetBounds(), 35.0, 25.0, False)
    errors = tools.ErrorCollector(m)
    with pytest.raises(meray.MERayError):
        render(m, prop, cam, 64)
    errors.close()
    g.GetPointData().GetScalars().SetValue(7, small_grid.GetPointData().GetScalars().GetValue(7))
    g.GetPointData().GetScalars().Modified()
    image = render(m, prop, cam, 64)
    assert m.GetLastErrorMessage() == "", f"no error after the fix, got {m.GetLastErrorMessage()!r}"
    assert n_covered(image) > 500, f"covered {n_covered(image)} > 500 pixels after the fix"


@pytest.mark.parametrize("case", BAD_INPUTS[:-1], ids=[c[0] for c in BAD_INPUTS[:-1]])
def test07_bad_input_in_render_window_does_not_crash(small_grid, hexahedra, tools, case):
    """mapper.Render() in a window with bad input reports the error and the window still
    renders its other props (an opaque green square at the volume's centre)."""
    grid, m, prop, cam, expected, _ = _bad_setup(case, small_grid, hexahedra, tools)
    win = tools.Window(64)
    win.add_volume(m, prop)
    square = vtkPlaneSource()
    square.SetOrigin(-1, -1, 0)
    square.SetPoint1(1, -1, 0)
    square.SetPoint2(-1, 1, 0)
    actor = vtkActor()
    actor.SetMapper(vtkPolyDataMapper())
    actor.GetMapper().SetInputConnection(square.GetOutputPort())
    actor.GetProperty().SetColor(0.0, 1.0, 0.0)
    actor.GetProperty().LightingOff()
    win.renderer.AddActor(actor)
    errors = tools.ErrorCollector(m)
    try:
        image = win.render(cam)
    finally:
        errors.close()
        win.close()
    message = m.GetLastErrorMessage()
    assert all(t in message for t in expected), f"error {message!r} must contain {expected}"
    assert errors.messages, "an ErrorEvent must be emitted"
    green = (image[..., 1] > 0.99) & (image[..., 0] < 0.01)
    assert green.sum() > 100, f"the window must still draw the green square: {int(green.sum())} > 100 pixels"
    others = ~green
    assert float(image[others][:, :3].max()) < 0.5, "no volume image may be drawn for bad input"


# ---------------------------------------------------------------------------------------------
# F. State reuse between frames, memory per tetrahedron
# ---------------------------------------------------------------------------------------------


def frame_flags(m):
    return (m.GetLastFrameRebuiltTopology(), m.GetLastFrameTransformedPoints(),
            m.GetLastFrameRebuiltTransferFunction())


def phase_seconds(m):
    """The last frame's timed parts that are 0 when the frame kept what they build."""
    return {"cells": m.GetLastCellConversionSeconds(), "topology": m.GetLastTopologySeconds(),
            "arrays": m.GetLastArraySeconds(), "view": m.GetLastViewSeconds(),
            "visibility": m.GetLastVisibilitySeconds()}


@pytest.mark.parametrize("path", ["window_less", "window"])
@pytest.mark.parametrize("mode", ["ME", "EME"])
def test08_state_reuse_between_frames(combustion, tools, figures, mode, path):
    prop = scene_property(tools, combustion)
    cam = tools.camera(combustion.GetBounds(), 35.0, 25.0, False)
    m = mapper_for(combustion, mode)
    if path == "window":
        win = tools.Window(SIZE)
        win.add_volume(m, prop)
        win.renderer.SetActiveCamera(cam)

        def frame():
            win.window.Render()
            assert m.GetLastErrorMessage() == "", m.GetLastErrorMessage()
    else:
        vol = meray.make_volume(m, prop)

        def frame():
            meray.render_array(m, vol, cam, SIZE, SIZE)

    frame()
    first = (frame_flags(m), m.GetCachedFaceCount(), m.GetLastRenderSeconds())
    assert first[0] == (True, True, True), (
        f"first frame builds topology, points and tables: (topology, points, TF) = {first[0]}")
    phases = phase_seconds(m)
    assert all(t > 0.0 for t in phases.values()), f"the first frame times each part it builds: {phases}"
    assert phases["cells"] + phases["topology"] + phases["arrays"] <= m.GetLastPreprocessSeconds(), (
        f"cell conversion, topology and arrays are parts of the preprocessing: {phases}, "
        f"preprocess {m.GetLastPreprocessSeconds()}")
    assert phases["visibility"] + m.GetLastFrontFaceSeconds() <= m.GetLastSetupSeconds(), (
        f"visibility and front faces are parts of the setup: {phases}, front faces "
        f"{m.GetLastFrontFaceSeconds()}, setup {m.GetLastSetupSeconds()}")

    cam.Azimuth(10.0)  # camera-only change
    frame()
    moved = (frame_flags(m), m.GetCachedFaceCount(), m.GetLastRenderSeconds())
    assert moved[0] == (False, True, False), (
        f"camera-only change: (topology, points, TF) = {moved[0]}, expected (False, True, False)")

    opacity = prop.GetScalarOpacity()
    opacity.AddPoint(opacity.GetRange()[1], 0.5)  # transfer-function-only change
    frame()
    tf = (frame_flags(m), m.GetCachedFaceCount(), m.GetLastRenderSeconds())
    assert tf[0] == (False, False, True), (
        f"TF-only change: (topology, points, TF) = {tf[0]}, expected (False, False, True)")

    frame()
    assert frame_flags(m) == (False, False, False), f"nothing changed: flags {frame_flags(m)}"
    phases = phase_seconds(m)
    assert all(t == 0.0 for t in phases.values()), f"nothing changed, nothing rebuilt: {phases}"
    if path == "window":
        win.close()

    figures(f"F state reuse {mode} {path}",
            f"cached faces first/after camera move/after TF change {first[1]}/{moved[1]}/{tf[1]}; "
            f"frame seconds {first[2]:.3f}/{moved[2]:.3f}/{tf[2]:.3f}; face cache bytes "
            f"{m.GetFaceCacheBytes()}")
    if mode == "ME":
        # Tetrahedra: ME's cell and point records (32 B a cell, 32 B a point), no face
        # records; those of other cells and their update by a new view: TestCells test16.
        n = combustion.GetNumberOfCells() + combustion.GetNumberOfPoints()
        assert first[1] == moved[1] == tf[1] == 0, f"ME keeps no face records for tetrahedra: {first[1]}"
        assert m.GetFaceCacheBytes() == 32 * n, (
            f"ME's records {m.GetFaceCacheBytes()} B; expected 32 a cell and 32 a point")
    else:
        assert m.GetFaceCacheBytes() == 0, f"EME stores no faces: {m.GetFaceCacheBytes()} bytes (tolerance 0)"
        assert m.GetCachedFaceCount() == 0, f"EME caches no faces: {m.GetCachedFaceCount()}"


def test09_state_reuse_after_input_change(small_grid, tools):
    """Moving the points transforms them again without rebuilding the topology or the tables;
    a new grid rebuilds the topology."""
    g = copy_grid(small_grid)
    prop = tools.make_property(g.GetScalarRange(), 1.0, 5.0)
    cam = tools.camera(g.GetBounds(), 35.0, 25.0, False)
    m = mapper_for(g)
    vol = meray.make_volume(m, prop)  # one volume: vtkVolume::SetProperty touches the property
    meray.render_array(m, vol, cam, 64, 64)
    x, y, z = g.GetPoints().GetPoint(0)
    g.GetPoints().SetPoint(0, x + 0.01, y, z)
    g.GetPoints().Modified()
    meray.render_array(m, vol, cam, 64, 64)
    assert frame_flags(m) == (False, True, False), f"moved points: (topology, points, TF) = {frame_flags(m)}"
    m.SetInputData(meray.data.rt_analytic(3))
    meray.render_array(m, vol, cam, 64, 64)
    assert frame_flags(m)[0], f"a new grid rebuilds the topology: flags {frame_flags(m)}"


@pytest.mark.parametrize("projection", PROJECTIONS)
def test10_auxiliary_bytes_per_tet(combustion, tools, figures, projection):
    """Auxiliary memory (everything beyond the input grid) of a 512 x 512 frame of the whole
    combustion chamber (fit_camera framing, oblique view): EME <= 24 B/tet, ME <= 64 B/tet, per
    cell, i.e. without the default integrator's pre-integration table (a fixed 128 KiB)."""
    n = combustion.GetNumberOfCells()
    prop = scene_property(tools, combustion)
    cam = tools.camera(combustion.GetBounds(), *VIEWS[projection], projection == "parallel")
    per_tet = {}
    for mode in ("EME", "ME"):
        m = mapper_for(combustion, mode)
        t0 = time.perf_counter()
        render(m, prop, cam, 512)
        first = time.perf_counter() - t0
        t0 = time.perf_counter()
        render(m, prop, cam, 512)
        again = time.perf_counter() - t0
        assert m.GetLastLostRayCount() == 0, f"lost rays {m.GetLastLostRayCount()}; tolerance 0"
        assert m.GetLastMissingRayCount() == 0, f"missing {m.GetLastMissingRayCount()}; tolerance 0"
        table = m.GetPreIntegrationTableBytes()
        assert table == 8 * 128 * 128, f"pre-integration table {table} B; expected 128^2 doubles"
        per_tet[mode] = (m.GetAuxiliaryBytes() - table) / n
        figures(f"F bytes/tet {mode} combustion 512^2 {projection}",
                f"{per_tet[mode]:.2f} B/tet = neighbours {m.GetNeighborBytes() / n:.2f} + view points "
                f"{m.GetViewPointBytes() / n:.2f} + face cache {m.GetFaceCacheBytes() / n:.2f} "
                f"({m.GetCachedFaceCount()} faces) + entry lists {m.GetEntryListBytes() / n:.2f} + "
                f"copies {m.GetCopiedArrayBytes() / n:.2f}; peak topology build "
                f"{m.GetPeakTopologyBytes() / n:.2f} B/tet; rays {m.GetLastRayCount()}; first frame "
                f"{first:.2f} s, second {again:.2f} s (ray casting {m.GetLastRaySeconds():.2f} s)")
    assert per_tet["EME"] <= 24.0, f"EME auxiliary bytes/tet {per_tet['EME']:.2f}; target <= 24"
    assert per_tet["ME"] <= 64.0, f"ME auxiliary bytes/tet {per_tet['ME']:.2f}; target <= 64"


# ---------------------------------------------------------------------------------------------
# G. Opaque geometry in the z-buffer
# ---------------------------------------------------------------------------------------------

# A box [-1, 1] x [-1, 1] x [0, 2] of constant attenuation SIGMA (white, constant scalar 1) and
# an opaque black unlit polygon z = z_p over x in [-2, 0], y in [-2, 2] cutting through it.
BOX = (-1.0, 1.0, -1.0, 1.0, 0.0, 2.0)
SIGMA = 0.5
GEO_SIZE = 128


@pytest.fixture(scope="module")
def box():
    return box_mesh(6, BOX)


def geometry_camera(parallel, azimuth, elevation):
    cam = vtkCamera()
    cam.SetFocalPoint(0.0, 0.0, 1.0)
    cam.SetPosition(0.0, 0.0, 6.0)
    cam.SetViewUp(0.0, 1.0, 0.0)
    cam.Azimuth(azimuth)
    cam.Elevation(elevation)
    cam.OrthogonalizeViewUp()
    cam.SetParallelProjection(parallel)
    cam.SetParallelScale(1.6)
    cam.SetViewAngle(38.0)
    # Tight clipping range around the box (the plane's far corners may be clipped: no volume there).
    direction = np.array(cam.GetDirectionOfProjection())
    position = np.array(cam.GetPosition())
    corners = np.array([(x, y, z) for x in BOX[:2] for y in BOX[2:4] for z in BOX[4:]])
    depth = (corners - position) @ direction
    cam.SetClippingRange(depth.min() - 0.05, depth.max() + 0.05)
    return cam


def expected_alpha(cam, size, plane_z):
    """Analytic alpha 1 - exp(-SIGMA d), d = length of the ray inside the box before it hits the
    plane (if it does; None: no plane), for rays through pixel centres. (h, w), rows top first."""
    m = cam.GetCompositeProjectionTransformMatrix(1.0, -1.0, 1.0)
    pv = np.array([[m.GetElement(r, c) for c in range(4)] for r in range(4)])
    inv = np.linalg.inv(pv)
    lo = np.array(BOX[0::2])
    hi = np.array(BOX[1::2])
    i, j = np.meshgrid(np.arange(size) + 0.5, np.arange(size) + 0.5)
    ndc = np.stack([2 * i / size - 1, 2 * j / size - 1], axis=-1).reshape(-1, 2)
    ends = []
    for z in (-1.0, 1.0):
        p = np.concatenate([ndc, np.full((len(ndc), 1), z), np.ones((len(ndc), 1))], axis=1) @ inv.T
        ends.append(p[:, :3] / p[:, 3:4])
    origin, direction = ends[0], ends[1] - ends[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (lo - origin) / direction
        t2 = (hi - origin) / direction
    t_in = np.nanmax(np.minimum(t1, t2), axis=1)
    t_out = np.nanmin(np.maximum(t1, t2), axis=1)
    if plane_z is not None:
        with np.errstate(divide="ignore", invalid="ignore"):
            tp = (plane_z - origin[:, 2]) / direction[:, 2]
        hit = origin + tp[:, None] * direction
        on_plane = (tp > 0) & (hit[:, 0] >= -2) & (hit[:, 0] <= 0) & (np.abs(hit[:, 1]) <= 2)
        t_out = np.where(on_plane, np.minimum(t_out, tp), t_out)
    length = np.maximum(t_out - t_in, 0.0) * np.linalg.norm(direction, axis=1)
    return (1.0 - np.exp(-SIGMA * length)).reshape(size, size)[::-1]


def render_with_plane(tools, grid, cam, plane_z, intermix):
    m = mapper_for(grid)
    m.SetIntermixIntersectingGeometry(intermix)
    win = tools.Window(GEO_SIZE)
    win.renderer.AddActor(tools.plane_actor(plane_z))
    win.add_volume(m, tools.constant_property((0.0, 2.0), SIGMA))
    image = win.render(cam)
    win.close()
    return image, m


def window_model(tools, cam, plane_z):
    """The window image the analytic alphas give: rays through pixel centres (the mapper's
    default RayOffset 0.5), rounded to bytes (``window_bytes``: the window shows the mapper's
    image). Returns (modelled window alpha, analytic alpha of each ray)."""
    rays = expected_alpha(cam, GEO_SIZE, plane_z)
    model = tools.window_bytes(np.repeat(rays[..., None], 4, axis=-1))[..., 0]
    return model, rays


# Tolerance against the modelled window, over every pixel: the model rounds to bytes like the
# mapper; a value within the integrator's error of a half byte may round the other way (1/255).
GEO_TOL = 1.0 / 255


@pytest.mark.parametrize("parallel", [True, False], ids=["parallel", "perspective"])
def test11_opaque_geometry_stops_rays(box, tools, figures, parallel):
    """Rays stop at an opaque plane cutting the box in front of its centre (oblique view). The
    window's red channel (the volume's alpha: a white volume over a black plane and a black
    background) matches the analytic 1 - exp(-sigma d), d the length of the ray inside the box
    and in front of the plane, put through the display-path model, at every pixel."""
    plane_z = 1.3
    cam = geometry_camera(parallel, 20.0, 15.0)
    image, m = render_with_plane(tools, box, cam, plane_z, True)
    assert m.GetLastLostRayCount() == 0, f"lost rays {m.GetLastLostRayCount()}; tolerance 0"
    assert m.GetLastMissingRayCount() == 0, f"missing {m.GetLastMissingRayCount()}; tolerance 0"
    model, rays = window_model(tools, cam, plane_z)
    _, free_rays = window_model(tools, cam, None)
    cut = (rays < free_rays - 5.0 / 255) & (rays > 0.02)  # rays the plane shortens
    err = np.abs(image[..., 0] - model)
    figures(f"G opaque plane {'parallel' if parallel else 'perspective'}",
            f"{int((free_rays > 0).sum())} covered pixels, {int(cut.sum())} cut by the plane "
            f"(alpha {rays[cut].min():.3f}-{rays[cut].max():.3f} vs {free_rays[cut].min():.3f}-"
            f"{free_rays[cut].max():.3f} without it); max |window - analytic| over all pixels "
            f"{err.max() * 255:.2f}/255 ({err[cut].max() * 255:.2f}/255 on cut pixels)")
    assert cut.sum() > 1000, f"{int(cut.sum())} > 1000 pixels where the plane cuts the rays"
    assert err.max() <= GEO_TOL, (
        f"max |window red - analytic alpha| {err.max() * 255:.2f}/255; tolerance 1/255")


def test12_intermix_on_gives_less_volume_behind_plane_than_off(box, tools, figures):
    """Same scene with IntermixIntersectingGeometry on and off. Off, the rays cross the whole
    box, and VTK's display helper still shows the volume in front of the plane only because the
    plane is far back: with no requested depth the helper draws the image at the volume
    centre's display depth used as NDC depth, i.e. in the back quarter of the depth range (the
    same for vtkUnstructuredGridVolumeRayCastMapper). So the plane sits in the back eighth of
    the box and the clipping range is tight. On, the rays stop at the plane: less volume there,
    by the analytic amount."""
    plane_z = 0.25
    cam = geometry_camera(True, 0.0, 0.0)
    on, m_on = render_with_plane(tools, box, cam, plane_z, True)
    off, m_off = render_with_plane(tools, box, cam, plane_z, False)
    assert (m_on.GetLastLostRayCount(), m_off.GetLastLostRayCount()) == (0, 0), "no lost rays"
    assert (m_on.GetLastMissingRayCount(), m_off.GetLastMissingRayCount()) == (0, 0), \
        "no missing rays"
    model_on, rays_on = window_model(tools, cam, plane_z)
    model_off, rays_off = window_model(tools, cam, None)
    cut = (model_on < model_off - 5.0 / 255) & (rays_on < rays_off - 5.0 / 255)
    gain = (off[..., 0] - on[..., 0])[cut]
    err_on = float(np.abs(on[..., 0] - model_on).max())
    err_off = float(np.abs(off[..., 0] - model_off).max())
    figures("G intermix on vs off",
            f"{int(cut.sum())} pixels behind the plane: off - on = {gain.min() * 255:.2f}.."
            f"{gain.max() * 255:.2f}/255 (analytic {(rays_off - rays_on)[cut].mean() * 255:.2f}"
            f"/255); max |on - analytic| {err_on * 255:.2f}/255, max |off - analytic| "
            f"{err_off * 255:.2f}/255 (all pixels)")
    assert cut.sum() > 2000, f"{int(cut.sum())} > 2000 pixels behind the plane"
    assert gain.min() >= 10.0 / 255, (
        f"intermix on must show less volume behind the plane: min(off - on) = {gain.min() * 255:.2f}"
        "/255 >= 10/255 (analytic 12.5/255, 8-bit rounding of both)")
    assert err_on <= GEO_TOL, f"on: max |window - analytic| {err_on * 255:.2f}/255; tolerance 1/255"
    assert err_off <= GEO_TOL, f"off: max |window - analytic| {err_off * 255:.2f}/255; tolerance 1/255"


# ---------------------------------------------------------------------------------------------
# H. Image sample distance 2
# ---------------------------------------------------------------------------------------------


# RMSE bound (bytes, over covered pixels) of the ImageSampleDistance 2 image against the full
# one, window-less and in a window. Measured: combustion 1.67 (window 2.04), limb 2.69 (window
# 3.05); bounds = measured window value + ~50 %.
ISD2_RMSE = {"combustion": 3.0, "limb": 4.5}


@pytest.mark.parametrize("mesh", MESHES)
def test13_image_sample_distance_two(request, tools, figures, mesh):
    grid = request.getfixturevalue(mesh)
    prop = scene_property(tools, grid)
    cam = tools.camera(grid.GetBounds(), 35.0, 25.0, False, zoom=1.2)
    m = mapper_for(grid)
    full = render(m, prop, cam)
    rays_full = m.GetLastRayCount()
    m.SetImageSampleDistance(2.0)
    half = render(m, prop, cam)
    rays_half = m.GetLastRayCount()
    assert half.shape == full.shape, "ImageSampleDistance 2 still returns the requested size"
    err = tools.rmse(half, full, tools.covered(half, full)) * 255
    ratio = rays_half / rays_full
    # Window path too: the mapper scales the coarse image up, as RenderToImage does.
    win_full, w1 = tools.render_in_window(mapper_for(grid), prop, cam, SIZE)
    w1.close()
    coarse = mapper_for(grid)
    coarse.SetImageSampleDistance(2.0)
    win_half, w2 = tools.render_in_window(coarse, prop, cam, SIZE)
    w2.close()
    win_err = tools.rmse(win_half, win_full, tools.covered(win_half, win_full)) * 255
    win_ratio = coarse.GetLastRayCount() / rays_full
    figures(f"H ImageSampleDistance 2 {mesh}",
            f"RMSE vs full resolution {err:.2f}/255 (window {win_err:.2f}/255), rays "
            f"{rays_half}/{rays_full} = {ratio:.3f} (window {win_ratio:.3f})")
    assert 0.2 <= ratio <= 0.3, f"ray ratio {ratio:.3f} must be about 1/4 (tolerance 0.2..0.3)"
    assert 0.2 <= win_ratio <= 0.3, f"window ray ratio {win_ratio:.3f}: tolerance 0.2..0.3"
    assert err <= ISD2_RMSE[mesh], f"RMSE {err:.2f}/255; tolerance {ISD2_RMSE[mesh]}/255"
    assert win_err <= ISD2_RMSE[mesh], f"window RMSE {win_err:.2f}/255; tolerance {ISD2_RMSE[mesh]}/255"



# ---------------------------------------------------------------------------------------------
# I. Input with nothing to show, and far from the origin (issue 14): told, or kept
# ---------------------------------------------------------------------------------------------
#
# The rule: a warning where the picture is blank because of the data -- every cell has zero
# volume, or a constant scalar field meets zero opacity. A constant field that the transfer
# function gives an opacity is a homogeneous medium and renders without a warning.


class WarningCollector:
    """Observer collecting WarningEvent messages of a VTK object (keeps them off stderr)."""

    def __init__(self, obj):
        self.obj = obj
        self.messages = []
        self.tag = obj.AddObserver(vtkCommand.WarningEvent, self.on_warning)

    @calldata_type(VTK_STRING)  # the message arrives as calldata
    def on_warning(self, obj, event, calldata=None):
        self.messages.append(str(calldata) if calldata is not None else event)

    def close(self):
        self.obj.RemoveObserver(self.tag)


def _render_collecting_warnings(m, prop, cam, size=64):
    warnings = WarningCollector(m)
    try:
        image = render(m, prop, cam, size)
    finally:
        warnings.close()
    return image, warnings.messages


def _flat_grids():
    # Literal: the unit square of the plane z = 0.25 as two tetrahedra (each flat: its four
    # points coplanar), and as a hexahedron whose top and bottom coincide.
    from vtkmodules.vtkCommonDataModel import VTK_HEXAHEDRON

    square = [(0, 0, 0.25), (1, 0, 0.25), (1, 1, 0.25), (0, 1, 0.25), (0.5, 0.5, 0.25)]
    tets = tet_grid(square, [(0, 1, 2, 4), (0, 2, 3, 4)], [1.0, 2.0, 3.0, 4.0, 5.0])
    hexa = tet_grid(square[:4] + square[:4], [], [1.0, 2.0, 3.0, 4.0] * 2)
    hexa.InsertNextCell(VTK_HEXAHEDRON, 8, list(range(8)))
    return {"tetrahedra": tets, "hexahedron": hexa}


@pytest.mark.parametrize("kind", ["tetrahedra", "hexahedron"])
def test14_zero_volume_grid_renders_blank_with_a_warning(tools, kind):
    grid = _flat_grids()[kind]
    prop = tools.constant_property((0.0, 10.0), 5.0)
    cam = tools.camera(grid.GetBounds(), 30.0, 40.0, False)
    image, warnings = _render_collecting_warnings(mapper_for(grid, "EME"), prop, cam)
    # Blank up to the view transform's rounding, which leaves the flat hexahedron a sliver of
    # ~1e-16 (alpha ~1e-15 where a ray walks it); 1e-12 is far below one 8-bit step.
    assert image.max() <= 1e-12, "a grid of zero-volume cells has no inside: blank"
    assert any("zero volume" in w and "blank" in w for w in warnings), warnings
    # A grid with volume is not warned about.
    _, warnings = _render_collecting_warnings(mapper_for(box_mesh(2, (0, 1, 0, 1, 0, 1)), "EME"),
                                              prop, cam)
    assert not any("zero volume" in w for w in warnings), warnings


def test15_constant_field_blank_only_with_a_warning(tools):
    grid = box_mesh(2, (0, 1, 0, 1, 0, 1), value=3.0)
    cam = tools.camera(grid.GetBounds(), 30.0, 40.0, False)
    # Opacity ramp 0 -> 1 over [3, 4]: the field's single value gets none.
    image, warnings = _render_collecting_warnings(mapper_for(grid, "EME"),
                                                  tools.make_property((3.0, 4.0), 1.0, 1.0), cam)
    assert image.max() == 0.0
    assert any("is constant" in w and "blank" in w for w in warnings), warnings
    # Over [2, 3] it gets opacity 1: a homogeneous medium, rendered, no warning.
    image, warnings = _render_collecting_warnings(mapper_for(grid, "EME"),
                                                  tools.make_property((2.0, 3.0), 1.0, 1.0), cam)
    assert n_covered(image) > 100
    assert not any("constant" in w for w in warnings), warnings


def _unit_box(offset):
    """meray.data.rt_analytic(2) mapped onto [0, 1]^3 + offset (point coordinates 0, 0.5, 1
    plus the offset: exact doubles at 1e15, whose ulp is 0.125)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    grid = copy_grid(meray.data.rt_analytic(2))
    xyz = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64) * 0.5 + 0.5 + offset
    pts = vtkPoints()
    pts.SetDataTypeToDouble()
    pts.SetData(numpy_to_vtk(xyz, deep=True))
    grid.SetPoints(pts)
    return grid


@pytest.mark.parametrize("parallel", [False, True], ids=["perspective", "parallel"])
def test16_mesh_far_from_the_origin_keeps_its_picture(tools, figures, parallel):
    # Literal: the unit box at 1e15 (all three coordinates) and at 0, seen from its centre +
    # (2.5, 1.5, 3.5) (exact at 1e15 too): the same picture. It was alpha 0.229 against
    # 0.217: the view transform's products of ~1e15 carried ~0.1 of rounding.
    images = []
    for offset in (0.0, 1e15):
        grid = _unit_box(offset)
        cam = vtkCamera()
        centre = offset + 0.5
        cam.SetFocalPoint(centre, centre, centre)
        cam.SetPosition(centre + 2.5, centre + 1.5, centre + 3.5)
        cam.SetViewUp(0.0, 1.0, 0.0)
        cam.SetViewAngle(30.0)
        cam.SetParallelProjection(parallel)
        cam.SetParallelScale(1.0)
        prop = tools.constant_property((-1e9, 1e9), 1.0)
        images.append(render(mapper_for(grid, "EME"), prop, cam, 64))
    diff = float(np.abs(images[1] - images[0]).max())
    mean = [float(img[..., 3].mean()) for img in images]
    figures(f"I far mesh {'parallel' if parallel else 'perspective'}",
            f"mean alpha at the origin {mean[0]:.6f}, at 1e15 {mean[1]:.6f}, max difference {diff:.2e}")
    assert n_covered(images[0]) > 500
    # Float32 output; the view points agree to ~1e-16 of the extent.
    assert diff <= 1e-6, f"the picture at 1e15 differs by {diff:.3g} (tolerance 1e-6)"


@pytest.mark.parametrize("projection", PROJECTIONS)
@pytest.mark.parametrize("walk", ["scalar", "avx2"])
def test17_me_tetrahedra_equal_eme_bit_for_bit(combustion, tools, figures, walk, projection):
    """ME walks a tetrahedral mesh through its cell records with EME's arithmetic: the same
    image bit for bit, on either walk, within 64 auxiliary bytes a tetrahedron."""
    prop = scene_property(tools, combustion)
    cam = tools.camera(combustion.GetBounds(), *VIEWS[projection], projection == "parallel", zoom=1.2)
    n = combustion.GetNumberOfCells()
    images, per_tet = {}, {}
    for mode in ("EME", "ME"):
        m = mapper_for(combustion, mode)
        m.SetVectorized(walk == "avx2")
        images[mode] = render(m, prop, cam, 128)
        assert m.GetLastLostRayCount() == 0, f"lost rays {m.GetLastLostRayCount()}; tolerance 0"
        per_tet[mode] = (m.GetAuxiliaryBytes() - m.GetPreIntegrationTableBytes()) / n
    figures(f"B ME cell records {walk} {projection}",
            f"auxiliary B/tet EME {per_tet['EME']:.2f}, ME {per_tet['ME']:.2f} (128^2)")
    assert n_covered(images["ME"]) > 2000, "the view must cover > 2000 pixels"
    assert np.array_equal(images["ME"], images["EME"]), (
        f"max |ME - EME| = {float(np.abs(images['ME'] - images['EME']).max()):.3g}; tolerance 0")
    assert per_tet["ME"] <= 64.0, f"ME auxiliary bytes/tet {per_tet['ME']:.2f}; target <= 64"


@pytest.mark.parametrize("cell_type", [17, 20, 38, 43, 60, 67, 74, 81, 200, 255])
def test_cell_type_without_a_vtk_cell_class(rt20, cell_type):
    """Issue 25 item 1, literally: a valid 40,000-tet grid plus one InsertNextCell(type, ...)
    of a type VTK has no cell object for crashed RenderToImage (exit 139: the mapper asked
    GetCell(c)->GetCellDimension() of a null cell). Now the kind comes from the type id: a 3D
    cell meray does not render, or an id that is no VTK cell type, is a MERayError naming the
    cell and the type; a lower-dimensional one (type 60, a higher-order edge) is left out with
    the mapper's warning, as 2D cells are. The mapper renders the valid grid afterwards."""
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

    grid = vtkUnstructuredGrid()
    grid.DeepCopy(rt20)
    grid.InsertNextCell(cell_type, 4, [0, 1, 2, 3])
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    lo, hi = rt20.GetPointData().GetScalars().GetRange()
    prop = meray.transfer_property([(lo, (1, 1, 1)), (hi, (1, 1, 1))], [(lo, 0.0), (hi, 1.0)], 5.0)
    cam = meray.fit_camera(grid.GetBounds())
    dimension = meray.vtkMERayVolumeMapper.GetCellTypeDimension(cell_type)
    if 0 <= dimension < 3:
        image = meray.render_array(m, meray.make_volume(m, prop), cam, 32, 32)
        assert image[..., 3].max() > 0.1, "the tetrahedra render, the edge is left out"
        assert m.GetLastErrorMessage() == ""
    else:
        with pytest.raises(meray.MERayError) as error:
            meray.render_array(m, meray.make_volume(m, prop), cam, 32, 32)
        message = str(error.value)
        assert "cell 40000" in message and f"type {cell_type}" in message, message
        assert ("no VTK cell type" in message) == (dimension < 0), message
    m.SetInputData(rt20)
    image = meray.render_array(m, meray.make_volume(m, prop), cam, 32, 32)
    assert image[..., 3].max() > 0.1, "the valid grid renders after the error"


OUT_OF_MEMORY_SCRIPT = """
import resource, sys
import meray
grid = meray.data.combustion_chamber()
m = meray.vtkMERayVolumeMapper()
m.SetInputData(grid)
m.SetNumberOfThreads(2)  # thread stacks count against the limit: the same on every machine
lo, hi = grid.GetPointData().GetScalars().GetRange()
prop = meray.transfer_property([(lo, (1, 1, 1)), (hi, (1, 1, 1))], [(lo, 0.0), (hi, 1.0)], 1.0)
volume = meray.make_volume(m, prop)
cam = meray.fit_camera(grid.GetBounds())
soft, hard = resource.getrlimit(resource.RLIMIT_AS)
size = next(int(line.split()[1]) * 1024 for line in open("/proc/self/status")
            if line.startswith("VmSize:"))
# 1 GiB above what the process has mapped now: far below the 4 GiB image, whatever the start.
resource.setrlimit(resource.RLIMIT_AS, (size + 2**30, hard))
m.SetImageSampleDistance(float(sys.argv[2]) if len(sys.argv) > 2 else 1.0)
size = int(sys.argv[1]) if len(sys.argv) > 1 else 16384
try:
    meray.render_array(m, volume, cam, size, size)
    print("RENDERED")
except meray.MERayError as error:
    print("ERROR", error)
resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
m.SetImageSampleDistance(1.0)
image = meray.render_array(m, volume, cam, 64, 64)
print("AGAIN", float(image[..., 3].max()))
"""


def test_out_of_memory_is_an_error_and_the_mapper_renders_again(tmp_path):
    """Issue 25 item 2, the literal case: a 16384^2 render of the chamber in a process limited
    in address space (here 1 GiB above what it has mapped) ended in SIGABRT (std::bad_alloc escaping RenderToImage, from a
    worker thread too). Now MERayError saying out of memory with the image's size and what it
    takes, and once the limit is lifted the same mapper renders."""
    result = subprocess.run([sys.executable, "-c", OUT_OF_MEMORY_SCRIPT], capture_output=True,
                            text=True, timeout=600, env=dict(os.environ))
    assert result.returncode == 0, f"exit {result.returncode}:\n{result.stderr[-2000:]}"
    lines = result.stdout.splitlines()
    error = next((line for line in lines if line.startswith("ERROR")), "")
    assert "out of memory" in error and "16384 x 16384" in error and "GiB" in error, lines
    again = next(line for line in lines if line.startswith("AGAIN"))
    assert float(again.split()[1]) > 0.1, "the mapper renders again once memory is there"


def test_out_of_memory_message_counts_the_rays_of_a_fine_sample_distance():
    """Found by the issue 25 audit: at ImageSampleDistance 0.1 the failing allocation is the
    ray image, 100 times the output's; the message named only the output (0.73 GiB at 7000²).
    Here 3000² at 0.1: 0.13 GiB of output, 13.4 GiB of rays, 1 GiB allowed."""
    result = subprocess.run([sys.executable, "-c", OUT_OF_MEMORY_SCRIPT, "3000", "0.1"],
                            capture_output=True, text=True, timeout=600, env=dict(os.environ))
    assert result.returncode == 0, f"exit {result.returncode}:\n{result.stderr[-2000:]}"
    error = next((line for line in result.stdout.splitlines() if line.startswith("ERROR")), "")
    assert "out of memory" in error and "ImageSampleDistance 0.1" in error and "13.4 GiB" in error, error


@pytest.mark.parametrize("setter, value", [
    ("SetImageSampleDistance", 2.0), ("SetMinimumImageSampleDistance", 2.0),
    ("SetMaximumImageSampleDistance", 3.0), ("SetMaximumOpacity", 0.5), ("SetRayOffset", 0.25),
    ("SetCellInterpolationTolerance", 0.01)])
def test_nan_settings_are_refused(setter, value):
    """Issue 25 item 7, the setters: NaN passed vtkSetClampMacro (a sample distance of NaN
    rendered as if 100, MaximumOpacity or RayOffset NaN rendered blank). Now an error naming
    the setting, and the setting unchanged; clamping is as before."""
    m = meray.vtkMERayVolumeMapper()
    getter = getattr(m, "G" + setter[1:])
    getattr(m, setter)(value)
    before, mtime = getter(), m.GetMTime()
    errors = []

    @calldata_type(VTK_STRING)
    def on_error(obj, event, text):
        errors.append(text)

    m.AddObserver(vtkCommand.ErrorEvent, on_error)
    getattr(m, setter)(float("nan"))
    assert getter() == before and m.GetMTime() == mtime, "the setting must stay"
    assert len(errors) == 1 and "NaN" in errors[0] and setter[3:] in errors[0], errors
    getattr(m, setter)(1e9)
    assert getter() < 1e9, "still clamped"


def test_nan_clip_box_is_refused():
    m = meray.vtkMERayVolumeMapper()
    m.SetRayClipBox(0, 1, float("-inf"), float("inf"), 0, 1)
    errors = []
    m.AddObserver(vtkCommand.ErrorEvent, lambda obj, event: errors.append(event))
    m.SetRayClipBox(0, float("nan"), 0, 1, 0, 1)
    assert m.GetRayClipBox() == (0.0, 1.0, float("-inf"), float("inf"), 0.0, 1.0)
    assert errors == ["ErrorEvent"]
