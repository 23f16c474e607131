"""What vtkMERayVolumeMapper does with input or settings it cannot draw: a clear MERayError and
no crash for bad input, window-less and in a render window, and a mapper that renders again
afterwards; a warning where the picture is blank because of the data; a mesh far from the
origin keeps its picture; cell types VTK has no cell class for; running out of memory; NaN
settings refused.
"""

import os
import subprocess
import sys

import numpy as np
import pytest

import meray
from conftest import tet_grid
from mapper_scenes import (
    SIZE,
    box_mesh,
    copy_grid,
    mapper_for,
    n_covered,
    render,
)
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand, vtkPoints, vtkStringArray
from vtkmodules.vtkCommonDataModel import VTK_TRIANGLE, vtkCellArray, vtkUnstructuredGrid
from vtkmodules.vtkFiltersSources import vtkPlaneSource
from vtkmodules.vtkRenderingCore import vtkActor, vtkCamera, vtkPolyDataMapper

# ---------------------------------------------------------------------------------------------
# E. Bad input: a clear MERayError, no crash
# ---------------------------------------------------------------------------------------------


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
from meray import benchtools
grid = meray.data.combustion_chamber()
m = meray.vtkMERayVolumeMapper()
m.SetInputData(grid)
m.SetNumberOfThreads(2)  # thread stacks count against the limit: the same on every machine
lo, hi = grid.GetPointData().GetScalars().GetRange()
prop = meray.transfer_property([(lo, (1, 1, 1)), (hi, (1, 1, 1))], [(lo, 0.0), (hi, 1.0)], 1.0)
volume = meray.make_volume(m, prop)
cam = meray.fit_camera(grid.GetBounds())
soft, hard = resource.getrlimit(resource.RLIMIT_AS)
size = benchtools.proc_fields("/proc/self/status", ("VmSize",))["VmSize"]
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
