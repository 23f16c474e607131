"""The render window shows the picture the mapper computed (issue: the window came out brighter).

VTK 9.1's vtkOpenGLRayCastImageDisplayHelper draws a mapper's 8-bit image as a texture on a
viewport-sized quad with linear filtering, its texture coordinates inset by half a texel: window
pixel i of n samples texel-centre coordinate (t - 1)(i + 0.5) / n of the t texels in use. With one
texel per pixel (t = n, what vtkUnstructuredGridVolumeRayCastMapper uploads) the image is
stretched by n / (n - 1) about its centre and blended with its neighbours: a volume looks up to
half a pixel larger on every side, hence brighter at its silhouette. The blend function
(premultiplied colour, GL_ONE, GL_ONE_MINUS_SRC_ALPHA), the shader's pixel scale (1) and the
mapper's byte rounding were right. vtkMERayVolumeMapper draws its float image itself
(vtkMERayWindowImage): one texel per pixel fetched at the fragment's own pixel, the blend over
what is under it computed in float, so the window holds the float blend rounded once; it scales
a coarse image up itself, as RenderToImage does. test06 and test07 read the pixels back from the
X server (xwd of an on-screen window), as a person sees them.

The literal scene of the report: a homogeneous box (one voxel, 5 tetrahedra) of optical depth
up to ~2, 96^2, parallel projection, oblique view. The window image must equal RenderToImage's
float image within 8-bit rounding, and VTK's Bunyk mapper must still show the display's bias
(it documents VTK's behaviour; if a later VTK fixes it, this test says so).
"""

import os

import numpy as np
import pytest

import meray
import xscreen
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkRenderingVolume import (
    vtkUnstructuredGridHomogeneousRayIntegrator,
    vtkUnstructuredGridVolumeRayCastMapper,
)

SIZE = 96
SIGMA = 0.8  # attenuation per unit length: optical depth up to ~2 across the box
VIEW = (30.0, 20.0)  # azimuth, elevation
# A window pixel against the float value: the mapper rounds to the nearest byte, the texture
# filter returns that byte (both taps equal), the framebuffer stores it: half a byte, plus the
# float32 rounding of value * 255 + 0.5 at exact halves.
ROUNDING = (0.5 + 1e-3) / 255


def box_grid(bounds, cells=1):
    """A tetrahedralised box with the constant point scalar 1."""
    image = vtkImageData()
    image.SetDimensions(cells + 1, cells + 1, cells + 1)
    image.SetOrigin(bounds[0], bounds[2], bounds[4])
    image.SetSpacing(*[(bounds[2 * k + 1] - bounds[2 * k]) / cells for k in range(3)])
    values = numpy_to_vtk(np.ones((cells + 1) ** 3, dtype=np.float32), deep=True)
    values.SetName("value")
    image.GetPointData().SetScalars(values)
    return meray.data.tetrahedralise(image)


@pytest.fixture(scope="module")
def box():
    return box_grid((-1.0, 1.0, -1.0, 1.0, -1.0, 1.0))


def make_mapper(grid, offset=0.5, sample_distance=1.0):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetAutoAdjustSampleDistances(0)
    m.SetImageSampleDistance(sample_distance)
    m.SetRayOffset(offset)
    return m


def oblique_camera(tools, grid):
    return tools.camera(grid.GetBounds(), *VIEW, True)


def window_and_float(tools, grid, prop, cam, background=(0.0, 0.0, 0.0), **kw):
    """The mapper's window image and its RenderToImage image (same mapper, camera, size)."""
    m = make_mapper(grid, **kw)
    win = tools.Window(SIZE, background=background)
    win.add_volume(m, prop)
    try:
        window = win.render(cam)
    finally:
        win.close()
    assert m.GetLastErrorMessage() == "", m.GetLastErrorMessage()
    assert m.GetLastLostRayCount() == 0, f"lost rays {m.GetLastLostRayCount()}; tolerance 0"
    image = meray.render_array(m, meray.make_volume(m, prop), cam, SIZE, SIZE)
    return window, image


def bunyk_window(tools, grid, prop, cam):
    vm = vtkUnstructuredGridVolumeRayCastMapper()
    vm.SetInputData(grid)
    vm.SetRayIntegrator(vtkUnstructuredGridHomogeneousRayIntegrator())
    vm.AutoAdjustSampleDistancesOff()
    vm.SetImageSampleDistance(1.0)
    image, win = tools.render_in_window(vm, prop, cam, SIZE)
    win.close()
    return image


def test01_window_equals_float_image(box, tools, figures):
    """The literal scene: the window's RGBA equals RenderToImage's within 8-bit rounding at every
    pixel (before the fix: up to 10.9/255 brighter, 2.8/255 on average over the box)."""
    prop = tools.constant_property((0.0, 2.0), SIGMA)
    cam = oblique_camera(tools, box)
    window, image = window_and_float(tools, box, prop, cam)
    covered = image[..., 3] > 0
    depth = -np.log1p(-float(image[..., 3].max()))
    diff = window - image
    figures("W window vs float, box 96^2",
            f"covered {int(covered.sum())}, max optical depth {depth:.2f}, max |window - float| "
            f"{np.abs(diff).max() * 255:.3f}/255, mean {diff[covered].mean() * 255:+.3f}/255; "
            f"old display model max {np.abs(tools.display_resample(image) - image).max() * 255:.1f}"
            "/255")
    assert covered.sum() > 4000, "scene framing"
    assert 1.5 <= depth <= 2.5, f"optical depth up to {depth:.2f}: the reported scene has ~2"
    assert np.abs(diff).max() <= ROUNDING, (
        f"max |window - float| {np.abs(diff).max() * 255:.3f}/255; tolerance 0.5/255 (rounding)")


def test02_coarse_window_equals_scaled_image(box, tools, figures):
    """ImageSampleDistance 2.5: the window shows RenderToImage's bilinearly scaled-up image (the
    display's own filter used to scale the coarse image up differently)."""
    prop = tools.constant_property((0.0, 2.0), SIGMA)
    cam = oblique_camera(tools, box)
    window, image = window_and_float(tools, box, prop, cam, sample_distance=2.5)
    err = np.abs(window - image).max()
    figures("W coarse window vs float", f"ImageSampleDistance 2.5: max {err * 255:.3f}/255")
    assert image[..., 3].max() > 0.5, "scene framing"
    assert err <= ROUNDING, f"max |window - float| {err * 255:.3f}/255; tolerance 0.5/255"


def test03_premultiplied_blend_over_background(box, tools, figures):
    """A coloured volume over a coloured background: the window is the premultiplied float
    colour plus background x (1 - float alpha), rounded once (max 0.5/255). GL's own blending
    into the 8-bit framebuffer would round colour and alpha to bytes first (up to 1.2/255 off
    here), and a straight-alpha blend would be off by tens of bytes."""
    bg = np.array([64.0, 128.0, 192.0]) / 255.0
    prop = tools.constant_property((0.0, 2.0), SIGMA, rgb=(1.0, 0.5, 0.25))
    cam = oblique_camera(tools, box)
    window, image = window_and_float(tools, box, prop, cam, background=tuple(bg))
    expected = image[..., :3] + bg * (1.0 - image[..., 3:4])
    texel = np.floor(np.clip(image, 0.0, 1.0) * 255.0 + 0.5) / 255.0
    byte_blend = texel[..., :3] + bg * (1.0 - texel[..., 3:4])
    straight = image[..., :3] * image[..., 3:4] + bg * (1.0 - image[..., 3:4])
    err = np.abs(window[..., :3] - expected).max()
    byte_err = np.abs(np.floor(byte_blend * 255.0 + 0.5) / 255.0 - expected).max()
    straight_err = np.abs(window[..., :3] - straight).max()
    figures("W blend over background",
            f"max {err * 255:.3f}/255 (a blend of byte-rounded texels {byte_err * 255:.2f}/255, "
            f"straight-alpha model {straight_err * 255:.1f}/255)")
    assert err <= ROUNDING, f"max {err * 255:.3f}/255; tolerance 0.5/255 (final rounding)"
    assert byte_err >= 1.0 / 255, "the scene must tell a float blend from a byte blend"
    assert straight_err >= 20.0 / 255, "the scene must tell the two blend functions apart"


def test04_one_pixel_column_stays_one_column(tools, figures):
    """A slab one pixel wide near the right edge of an axis-aligned parallel view: RenderToImage
    covers one column; so does the window (VTK's display would spread it over two columns
    there, where the stretch is half a pixel), and VTK's own Bunyk window shows the spread."""
    scale = 1.0  # parallel scale: the view is 2 units high, a pixel 2 / SIZE wide
    pixel = 2.0 * scale / SIZE
    column = 90
    x0 = -scale + (column + 0.25) * pixel  # rays through centres (0.5) and corners (0) inside
    slab = box_grid((x0, x0 + pixel, -0.5, 0.5, -0.5, 0.5))
    cam = meray.fit_camera((-1.0, 1.0, -1.0, 1.0, -0.5, 0.5), parallel=True)
    cam.SetParallelScale(scale)
    cam.SetFocalPoint(0.0, 0.0, 0.0)
    cam.SetPosition(0.0, 0.0, 5.0)
    cam.SetClippingRange(3.0, 7.0)  # VTK's mapper clips to it
    prop = tools.constant_property((0.0, 2.0), 20.0)
    window, image = window_and_float(tools, slab, prop, cam)
    columns = lambda im: np.nonzero(im[..., 3].max(axis=0) > 1.0 / 255)[0].tolist()  # noqa: E731
    bunyk = bunyk_window(tools, slab, prop, cam)
    figures("W one-pixel column",
            f"float columns {columns(image)}, window {columns(window)}, Bunyk window "
            f"{columns(bunyk)} (peak {bunyk[..., 3].max() * 255:.0f} vs float "
            f"{image[..., 3].max() * 255:.0f})")
    assert columns(image) == [column], f"float image columns {columns(image)}: scene framing"
    assert columns(window) == [column], f"window columns {columns(window)}; expected [{column}]"
    assert np.abs(window - image).max() <= ROUNDING
    assert len(columns(bunyk)) == 2, f"VTK's display spreads the column: {columns(bunyk)}"
    assert bunyk[..., 3].max() <= 0.75 * image[..., 3].max(), "and dims its peak"


def test05_bunyk_window_keeps_vtk_display_bias(box, tools, figures):
    """VTK's Bunyk mapper on the same scene, in the same kind of window: its image is the display
    helper's resampling of the right image (meray's float image with VTK's pixel-corner rays,
    truncated to bytes as VTK does and resampled: display_resample; measured within 0.94/255,
    the GPU's filter weights and final rounding), and so brighter than the right image
    (measured: mean +2.3/255, max 10.1/255)."""
    prop = tools.constant_property((0.0, 2.0), SIGMA)
    cam = oblique_camera(tools, box)
    m = make_mapper(box, offset=0.0)
    exact = meray.render_array(m, meray.make_volume(m, prop), cam, SIZE, SIZE)
    bunyk = bunyk_window(tools, box, prop, cam)
    covered = exact[..., 3] > 0
    bias = bunyk - exact
    model_err = np.abs(bunyk - tools.display_resample(exact, truncate=True)).max()
    figures("W Bunyk window bias",
            f"Bunyk window - float: mean {bias[covered].mean() * 255:+.2f}/255, max "
            f"{bias.max() * 255:.2f}/255; against the display model max {model_err * 255:.2f}/255")
    assert model_err <= 1.5 / 255, (
        f"Bunyk window vs modelled display of the exact image: max {model_err * 255:.2f}/255; "
        "tolerance 1.5/255 (filter weights, final rounding)")
    assert bias[covered].mean() >= 1.0 / 255, (
        f"Bunyk's window bias {bias[covered].mean() * 255:+.2f}/255 on average: VTK's display "
        "helper no longer stretches the image? (measured +2.3/255)")
    assert bias.max() >= 6.0 / 255, (
        f"Bunyk's largest excess {bias.max() * 255:.2f}/255 (measured 10.1/255)")


def screen_and_float(tools, grid, prop, cam, background, sample_distance=1.0, actor=None):
    """An on-screen window's pixels as the X server holds them (xwd of the window), its own
    read-back (what the off-screen tests compare) and RenderToImage's float image."""
    m = make_mapper(grid, sample_distance=sample_distance)
    win = tools.Window(SIZE, background=background, on_screen=True)
    if actor is not None:
        win.renderer.AddActor(actor)
    win.add_volume(m, prop)
    try:
        readback = win.render(cam)
        display = os.environ.get("DISPLAY")
        assert display, "an on-screen window needs an X display (ctest runs this under xvfb-run)"
        screen = xscreen.grab(display, xscreen.window_id(win.window))
    finally:
        win.close()
    assert m.GetLastErrorMessage() == "", m.GetLastErrorMessage()
    assert screen.shape == (SIZE, SIZE, 3), f"xwd of the window: {screen.shape}"
    image = meray.render_array(m, meray.make_volume(m, prop), cam, SIZE, SIZE)
    return screen.astype(np.float64) / 255.0, readback, image


@pytest.mark.parametrize("sample_distance", [1.0, 2.5], ids=["full", "coarse"])
def test06_screen_shows_float_image(box, tools, figures, sample_distance):
    """A plain on-screen vtkRenderWindow, read from the X server: the coloured volume over a
    coloured background is RenderToImage's float image blended once, premultiplied, over the
    background and rounded to bytes (max 0.5/255), at full resolution and with rays 2.5 pixels
    apart (the image scaled up as RenderToImage scales it)."""
    bg = np.array([64.0, 128.0, 192.0]) / 255.0
    prop = tools.constant_property((0.0, 2.0), SIGMA, rgb=(1.0, 0.5, 0.25))
    cam = oblique_camera(tools, box)
    screen, readback, image = screen_and_float(tools, box, prop, cam, tuple(bg),
                                               sample_distance)
    expected = image[..., :3] + bg * (1.0 - image[..., 3:4])
    err = np.abs(screen - expected).max()
    covered = int((image[..., 3] > 1.0 / 255).sum())
    figures(f"W screen vs float ({sample_distance} px)",
            f"xwd of an on-screen window, {covered} covered pixels: max |screen - float blend| "
            f"{err * 255:.3f}/255; screen = read-back: "
            f"{bool(np.array_equal(screen, readback[..., :3]))}")
    assert covered > 4000, "scene framing"
    assert err <= ROUNDING, f"max |screen - float blend| {err * 255:.3f}/255; tolerance 0.5/255"
    assert np.array_equal(screen, readback[..., :3]), "the screen shows what the window read back"


def test07_screen_with_opaque_geometry(box, tools, figures):
    """A black plane cutting the box (IntermixIntersectingGeometry on): on the screen the rays
    stop at the plane where it is in front (less volume there than without it), the plane hides
    nothing of the volume in front of it, and the screen equals the window's read-back, which
    test_mapper_zbuffer's test11 checks against the analytic path lengths."""
    prop = tools.constant_property((0.0, 2.0), SIGMA)
    cam = oblique_camera(tools, box)
    screen, readback, free = screen_and_float(tools, box, prop, cam, (0.0, 0.0, 0.0),
                                              actor=tools.plane_actor(0.3))
    shortened = (free[..., 0] - screen[..., 0]) > 5.0 / 255
    excess = (screen[..., 0] - free[..., 0]).max()
    figures("W screen with a plane",
            f"{int(shortened.sum())} pixels where the plane stops the rays, "
            f"{float((screen[..., 0][shortened] >= 2.0 / 255).mean()):.0%} of them with volume "
            f"in front of it; largest excess over the volume without it {excess * 255:.3f}/255")
    assert np.array_equal(screen, readback[..., :3]), "the screen shows what the window read back"
    assert shortened.sum() > 1000, f"{int(shortened.sum())} > 1000 pixels cut by the plane"
    # The volume in front of the plane stays: most cut pixels keep some of it (those where the
    # plane passes in front of the whole box, beside it, keep none).
    kept = float((screen[..., 0][shortened] >= 2.0 / 255).mean())
    assert kept > 0.5, f"{kept:.0%} of the cut pixels keep volume in front of the plane"
    assert excess <= ROUNDING, f"the plane added volume: {excess * 255:.3f}/255 (tolerance 0.5)"
