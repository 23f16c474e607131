"""Opaque geometry in the z-buffer stops vtkMERayVolumeMapper's rays: a box of constant
attenuation cut by an opaque plane gives the analytic opacity in front of the plane, with
intermixing on and off, in a real window.
"""

import numpy as np
import pytest

from mapper_scenes import box_mesh, mapper_for
from vtkmodules.vtkRenderingCore import vtkCamera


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
