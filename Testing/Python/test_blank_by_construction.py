"""Scenes whose picture is blank by construction, bad transfer-function nodes, and the messages
of degenerate cameras (issue 25 item 7; odd files: test_cli test19).

Each of these rendered blank with no word, or let a bad colour into the image, or gave a
message that sent the user the wrong way ("rescale the data", "no such file"). Now: a blank
scene renders transparent with one warning per cause (again only after the cause went away
and came back), and a bad node or camera is an error that names it.
"""

import numpy as np
import pytest

import meray
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow

SIZE = 48


class Scene:
    """rt_analytic(10) (5,000 tetrahedra), a white ramp, a fitted camera; the mapper's warnings
    and errors collected."""

    def __init__(self):
        self.grid = meray.data.rt_analytic(10)
        self.lo, self.hi = self.grid.GetPointData().GetScalars().GetRange()
        self.mapper = meray.vtkMERayVolumeMapper()
        self.mapper.SetInputData(self.grid)
        self.prop = meray.transfer_property([(self.lo, (1, 1, 1)), (self.hi, (1, 1, 1))],
                                            [(self.lo, 0.0), (self.hi, 1.0)], 5.0)
        self.volume = meray.make_volume(self.mapper, self.prop)
        self.camera = meray.fit_camera(self.grid.GetBounds(), 20.0, 10.0)
        self.warnings = []

        @calldata_type(VTK_STRING)
        def on_warning(obj, event, text):
            self.warnings.append(text)

        self.mapper.AddObserver(vtkCommand.WarningEvent, on_warning)

    def render(self):
        return meray.render_array(self.mapper, self.volume, self.camera, SIZE, SIZE)

    def take_warnings(self):
        taken, self.warnings = self.warnings, []
        return taken


def set_max_opacity_zero(s):
    s.mapper.SetMaximumOpacity(0.0)


def remove_opacity_nodes(s):
    s.prop.GetScalarOpacity().RemoveAllPoints()


def zero_opacity_nodes(s):
    f = s.prop.GetScalarOpacity()
    f.RemoveAllPoints()
    f.AddPoint(s.lo, 0.0)
    f.AddPoint(s.hi, 0.0)


def view_up_along_view(s):
    s.camera.SetViewUp(s.camera.GetDirectionOfProjection())


def scale_volume_by_zero(s):
    s.volume.SetScale(0.0, 1.0, 1.0)


def singular_user_matrix(s):
    from vtkmodules.vtkCommonMath import vtkMatrix4x4

    m = vtkMatrix4x4()
    for c in range(3):  # x' = 0: the mesh pressed into the plane x = 0
        m.SetElement(0, c, 0.0)
    s.volume.SetUserMatrix(m)


def all_points_at_one_place(s):
    points = s.grid.GetPoints()
    for i in range(points.GetNumberOfPoints()):
        points.SetPoint(i, 1.0, 2.0, 3.0)
    points.Modified()


BLANK = [
    (set_max_opacity_zero, "MaximumOpacity is 0"),
    (remove_opacity_nodes, "opacity transfer function is 0 over the whole range"),
    (zero_opacity_nodes, "opacity transfer function is 0 over the whole range"),
    (view_up_along_view, "view-up"),
    (scale_volume_by_zero, "volume's matrix is singular"),
    (singular_user_matrix, "volume's matrix is singular"),
    (all_points_at_one_place, "have zero volume"),
]


@pytest.mark.parametrize("edit, cause", BLANK, ids=[e.__name__ for e, _ in BLANK])
def test01_blank_by_construction_warns_once(edit, cause):
    """Each of the issue's blank scenes, literally: transparent (tolerance 0), one warning that
    names the cause and says blank, none on the next frame of the same scene."""
    s = Scene()
    assert (s.render()[..., 3] > 0.01).sum() > 300, "the scene covers > 300 pixels before"
    assert not s.take_warnings()
    edit(s)
    image = s.render()
    assert image.max() == 0.0, f"blank by construction: max {float(image.max())}"
    warned = s.take_warnings()
    assert len(warned) == 1 and cause in warned[0] and "blank" in warned[0], warned
    s.render()
    assert not s.take_warnings(), "once per cause"


def test02_warned_again_when_the_cause_comes_back():
    s = Scene()
    s.mapper.SetMaximumOpacity(0.0)
    s.render()
    assert len(s.take_warnings()) == 1
    s.mapper.SetMaximumOpacity(1.0)
    assert s.render()[..., 3].max() > 0.1 and not s.take_warnings()
    s.mapper.SetMaximumOpacity(0.0)
    s.render()
    assert len(s.take_warnings()) == 1, "the cause came back: warned again"


def test03_blank_scene_in_a_window_warns_and_draws_nothing():
    """Render() through a window, as users call it: the view-up along the view leaves the
    window's background (tolerance 0 of 255) and gives the warning."""
    from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter
    from vtkmodules.util.numpy_support import vtk_to_numpy

    s = Scene()
    ren = vtkRenderer()
    ren.SetBackground(0.2, 0.3, 0.4)
    ren.AddVolume(s.volume)
    ren.SetActiveCamera(s.camera)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(SIZE, SIZE)
    win.AddRenderer(ren)
    view_up_along_view(s)
    win.Render()
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.Update()
    pixels = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())[:, :3].astype(int)
    background = np.round(np.array([0.2, 0.3, 0.4]) * 255).astype(int)
    assert np.abs(pixels - background).max() <= 1, "only the background"
    assert len(s.take_warnings()) == 1
    win.Finalize()


@pytest.mark.parametrize("channel, node, expected", [
    ("colour", (float("nan"), 0.0, 0.0), "has (nan, 0, 0)"),
    ("colour", (1e30, 0.0, 0.0), "has (1e+30, 0, 0)"),
    ("colour", (0.5, -0.25, 0.0), "has (0.5, -0.25, 0)"),
    ("opacity", float("nan"), "has nan"),
    ("opacity", float("inf"), "has inf"),
])
def test04_bad_transfer_function_node_is_an_error(channel, node, expected):
    """A NaN colour node was taken as 0 and one of 1e30 flowed into the image (max 5.5e29):
    now an error naming the node, and the mapper renders once the node is gone."""
    s = Scene()
    middle = 0.5 * (s.lo + s.hi)
    if channel == "colour":
        s.prop.GetRGBTransferFunction().AddRGBPoint(middle, *node)
    else:
        s.prop.GetScalarOpacity().AddPoint(middle, node)
    with pytest.raises(meray.MERayError) as error:
        s.render()
    message = str(error.value)
    assert f"{channel} transfer function's node 1" in message and expected in message, message
    if channel == "colour":
        s.prop.GetRGBTransferFunction().RemovePoint(middle)
    else:
        s.prop.GetScalarOpacity().RemovePoint(middle)
    assert s.render()[..., 3].max() > 0.1


def focal_point_at_position(s):
    s.camera.SetFocalPoint(s.camera.GetPosition())


def parallel_scale_zero(s):
    s.camera.ParallelProjectionOn()
    s.camera.SetParallelScale(0.0)


def camera_position_nan(s):
    s.camera.SetPosition(float("nan"), 0.0, 0.0)


def volume_position_nan(s):
    s.volume.SetPosition(float("nan"), 0.0, 0.0)


CAMERAS = [
    (focal_point_at_position, "focal point is its position"),
    (parallel_scale_zero, "ParallelScale is 0"),
    (camera_position_nan, "camera's position, focal point or view-up holds NaN"),
    (volume_position_nan, "volume's matrix"),
]


@pytest.mark.parametrize("edit, expected", CAMERAS, ids=[e.__name__ for e, _ in CAMERAS])
def test05_degenerate_camera_says_what_is_wrong(edit, expected):
    """The focal point at the camera's position and a parallel scale of 0 said "rescale the
    data": now what is wrong, and never that."""
    s = Scene()
    edit(s)
    with pytest.raises(meray.MERayError) as error:
        s.render()
    message = str(error.value)
    assert expected in message, message
    if edit in (focal_point_at_position, parallel_scale_zero):
        assert "rescale" not in message, message


@pytest.mark.parametrize("channel", ["opacity", "colour"])
def test06_repeated_node_position_is_a_step(channel):
    """Found by the issue 25 audit: an opacity or colour function with two nodes at one scalar
    (AllowDuplicateScalarsOn: a step, as VTK evaluates it) kept only the first, so the step
    became a ramp (0.835 off). Now the picture equals the near-step with the second node 1e-9
    of the range above (tolerance 1e-5)."""
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
    from vtkmodules.vtkRenderingCore import vtkColorTransferFunction

    s = Scene()
    lo, hi = s.lo, s.hi
    mid, eps = 0.5 * (lo + hi), 1e-9 * (hi - lo)

    def image(second):
        opacity = vtkPiecewiseFunction()
        opacity.AllowDuplicateScalarsOn()
        color = vtkColorTransferFunction()
        color.AllowDuplicateScalarsOn()
        if channel == "opacity":
            for x, y in ((lo, 0.0), (mid, 0.0), (second, 1.0), (hi, 1.0)):
                opacity.AddPoint(x, y)
            color.AddRGBPoint(lo, 1, 1, 1)
            color.AddRGBPoint(hi, 1, 1, 1)
        else:
            opacity.AddPoint(lo, 0.5)
            opacity.AddPoint(hi, 0.5)
            for x, rgb in ((lo, (1, 0, 0)), (mid, (1, 0, 0)), (second, (0, 0, 1)), (hi, (0, 0, 1))):
                color.AddRGBPoint(x, *rgb)
        s.prop.SetScalarOpacity(opacity)
        s.prop.SetColor(color)
        return s.render()

    step, near = image(mid), image(mid + eps)
    assert (near[..., 3] > 0.01).sum() > 300
    assert np.abs(step - near).max() <= 1e-5, float(np.abs(step - near).max())


def test07_viewport_of_no_area_draws_nothing_without_an_error():
    """Found by the issue 25 audit: a renderer whose viewport has no area raised "the camera's
    pixel mapping is zero …" every frame. Now nothing is drawn and nothing reported."""
    s = Scene()
    errors = []
    s.mapper.AddObserver(vtkCommand.ErrorEvent, lambda obj, event: errors.append(event))
    ren = vtkRenderer()
    ren.SetViewport(0.5, 0.0, 0.5, 1.0)
    ren.AddVolume(s.volume)
    ren.SetActiveCamera(s.camera)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(SIZE, SIZE)
    win.AddRenderer(ren)
    win.Render()
    win.Render()
    assert not errors and s.mapper.GetLastErrorMessage() == "", s.mapper.GetLastErrorMessage()
    win.Finalize()
