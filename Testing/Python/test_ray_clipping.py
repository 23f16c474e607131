"""Ray clipping to a box (vtkMERayVolumeMapper::RayClipping): renders of boxes that partition
space, composited in depth order, equal the render of the whole.

This is what makes a distributed render exact at its seams: each ParaView rank integrates only
the part of each ray inside its own k-d tree region, so every ray segment is integrated by
exactly one rank (the plugin's MPI test checks the ranks; this one checks the mapper). The
scenes are those where seams hurt: a coarse Delaunay mesh whose large cells straddle the cuts,
the non-convex combustion chamber (rays leave and re-enter), the limb (cell scalars), the
mixed-cell mesh (hexahedra, wedges, pyramids: faces and native interpolation), with the eye
outside the cut planes and in one of them, perspective and parallel, scalar and vectorised
walks, EME and ME.

Compositing order: with the eye below every cut in x and y, every ray that reaches the data
runs towards +x and +y, so it meets the boxes in the order (x-, y-), then (x+, y-) or (x-, y+)
(never both: it crosses each cut plane once), then (x+, y+). With the eye in a cut plane
(perspective), a ray lies on one side of it: only one box contributes to each pixel.
"""
import itertools
import os

import numpy as np
import pytest
from vtkmodules.vtkRenderingCore import vtkCamera

import meray
import meshes

SIZE = 96
INF = float("inf")
# Linear integrator, no early termination: the parts of a ray compose exactly; what is left is
# float32 rounding of the images and of the composite (measured max 8.8e-8).
EXACT_TOL = 2e-6
# Pre-integrated: a segment split at a cut is looked up as two table entries instead of one
# (measured max 3.4e-6).
PREINTEGRATED_TOL = 1e-4
# Native interpolation: the sub-steps of a cell split at a cut restart there, a different but
# equally fine sampling of the same trilinear field (measured max 5.3e-5).
NATIVE_TOL = 2e-4


@pytest.fixture(scope="module")
def delaunay():
    return meshes.delaunay_grid()


@pytest.fixture(scope="module")
def mixed():
    return meray.data.read_grid(os.path.join(meray.data.data_dir(), "mixed_cells.vtu"))


def scalar_range(grid):
    array = grid.GetPointData().GetScalars() or grid.GetCellData().GetScalars()
    return array.GetRange()


def make_mapper(grid, integrator, mode, vectorized, interpolation=None):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetIntegrator(integrator)
    m.SetMode(mode)
    m.SetVectorized(vectorized)
    m.SetMaximumOpacity(1.0)
    if interpolation is not None:
        m.SetCellInterpolation(interpolation)
    return m


def render(m, prop, cam, box=None):
    if box is None:
        m.RayClippingOff()
    else:
        m.RayClippingOn()
        m.SetRayClipBox(*box)
    image = meray.render_array(m, meray.make_volume(m, prop), cam, SIZE, SIZE)
    assert m.GetLastErrorMessage() == "", m.GetLastErrorMessage()
    assert m.GetLastLostRayCount() == 0, f"lost rays {m.GetLastLostRayCount()}; tolerance 0"
    return image.astype(np.float64)


def over(front, back):
    """Premultiplied `front` over `back`."""
    return front + (1.0 - front[..., 3:4]) * back


def boxes(cx, cy=None):
    """The boxes of cuts at x = cx (and y = cy), in the compositing order of the module doc."""
    if cy is None:
        return [(-INF, cx, -INF, INF, -INF, INF), (cx, INF, -INF, INF, -INF, INF)]
    return [(-INF, cx, -INF, cy, -INF, INF), (cx, INF, -INF, cy, -INF, INF),
            (-INF, cx, cy, INF, -INF, INF), (cx, INF, cy, INF, -INF, INF)]


def composite(m, prop, cam, parts):
    image = np.zeros((SIZE, SIZE, 4))
    for box in reversed(parts):
        image = over(render(m, prop, cam, box), image)
    return image


def camera_from(position, focal, parallel=False, scale=None):
    cam = vtkCamera()
    cam.SetPosition(*position)
    cam.SetFocalPoint(*focal)
    cam.SetViewUp(0.0, 0.0, 1.0)
    cam.SetViewAngle(30.0)
    cam.SetParallelProjection(parallel)
    if scale is not None:
        cam.SetParallelScale(scale)
    return cam


def below_cuts_camera(grid, parallel=False):
    """An eye below the data in x and y (and above in z), looking at its centre."""
    b = grid.GetBounds()
    c = [(b[2 * k] + b[2 * k + 1]) / 2 for k in range(3)]
    d = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])
    return camera_from((b[0] - 1.2 * d, b[2] - 0.9 * d, c[2] + 0.7 * d), c, parallel, 0.75 * d)


def cuts_through(grid, fx=0.43, fy=0.57):
    b = grid.GetBounds()
    return b[0] + fx * (b[1] - b[0]), b[2] + fy * (b[3] - b[2])


MODES = [
    ("EME-vector", meray.vtkMERayVolumeMapper.EME, 1),
    ("EME-scalar", meray.vtkMERayVolumeMapper.EME, 0),
    ("ME-vector", meray.vtkMERayVolumeMapper.ME, 1),
]


@pytest.mark.parametrize("name, mode, vectorized", MODES, ids=[m[0] for m in MODES])
@pytest.mark.parametrize("parallel", [False, True], ids=["perspective", "parallel"])
def test01_delaunay_boxes_compose_to_the_whole(delaunay, tools, figures, name, mode, vectorized,
                                               parallel):
    """The coarse Delaunay mesh cut into 2 and 4 boxes through its cells: the boxes' renders
    composited equal the whole render within EXACT_TOL at every pixel (Linear integrator)."""
    lo, hi = scalar_range(delaunay)
    prop = tools.make_property((lo, hi), 1.0, 0.8)
    cam = below_cuts_camera(delaunay, parallel)
    m = make_mapper(delaunay, meray.vtkMERayVolumeMapper.LINEAR_INTEGRATOR, mode, vectorized)
    whole = render(m, prop, cam)
    cx, cy = cuts_through(delaunay)
    errs = []
    for parts in (boxes(cx), boxes(cx, cy)):
        err = np.abs(composite(m, prop, cam, parts) - whole).max()
        errs.append(err)
        assert err <= EXACT_TOL, f"{len(parts)} boxes: max |composite - whole| {err:.2e}"
    figures(f"C Delaunay boxes {name} {'parallel' if parallel else 'perspective'}",
            f"{delaunay.GetNumberOfCells()} cells, max alpha {whole[..., 3].max():.2f}: "
            f"max |composite - whole| 2 boxes {errs[0]:.1e}, 4 boxes {errs[1]:.1e}")
    assert whole[..., 3].max() > 0.5 and (whole[..., 3] > 0.01).mean() > 0.3, "scene framing"


def test02_eye_in_a_cut_plane(delaunay, tools, figures):
    """The worst case of a distributed render: the eye in the cut plane, looking along it, so
    the seam runs down the middle of the image. Each pixel comes from one box (the half-open
    boxes give the rays in the plane to the upper one) and the two renders add up to the whole
    within EXACT_TOL; each box alone misses a large part of the picture."""
    lo, hi = scalar_range(delaunay)
    prop = tools.make_property((lo, hi), 1.0, 0.8)
    cx, _ = cuts_through(delaunay, fx=0.5)
    b = delaunay.GetBounds()
    d = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])
    cam = camera_from((cx, b[2] - 1.5 * d, (b[4] + b[5]) / 2), (cx, 0.0, (b[4] + b[5]) / 2))
    m = make_mapper(delaunay, meray.vtkMERayVolumeMapper.LINEAR_INTEGRATOR,
                    meray.vtkMERayVolumeMapper.EME, 1)
    whole = render(m, prop, cam)
    left, right = (render(m, prop, cam, box) for box in boxes(cx))
    both = (left[..., 3] > 0) & (right[..., 3] > 0)
    err = np.abs(left + right - whole).max()
    figures("C eye in the cut plane",
            f"left {int((left[..., 3] > 0).sum())} px, right {int((right[..., 3] > 0).sum())} px, "
            f"both {int(both.sum())}; max |left + right - whole| {err:.1e}")
    assert not both.any(), f"{int(both.sum())} pixels got rays from both boxes"
    assert err <= EXACT_TOL, f"max |left + right - whole| {err:.2e}; tolerance {EXACT_TOL}"
    for part in (left, right):
        assert (part[..., 3] > 0.01).sum() > 0.3 * (whole[..., 3] > 0.01).sum(), "the seam framing"


@pytest.mark.parametrize("scene", ["combustion", "limb", "mixed-faces", "mixed-native"])
def test03_real_meshes_compose_to_the_whole(scene, combustion, limb, mixed, tools, figures):
    """Non-convex meshes (the chamber: rays leave and re-enter; the limb, cell scalars) and
    mixed cells (faces and native interpolation, sub-stepped): 4 boxes composite to the whole,
    with the Linear integrator within EXACT_TOL and the pre-integrated one within
    PREINTEGRATED_TOL (native interpolation: NATIVE_TOL)."""
    grid = {"combustion": combustion, "limb": limb}.get(scene, mixed)
    interpolation = {"mixed-faces": meray.vtkMERayVolumeMapper.FACE_INTERPOLATION,
                     "mixed-native": meray.vtkMERayVolumeMapper.NATIVE_INTERPOLATION}.get(scene)
    lo, hi = scalar_range(grid)
    prop = tools.make_property((lo, hi), 1.0, tools.diagonal(grid.GetBounds()) / 6)
    cam = below_cuts_camera(grid)
    cx, cy = cuts_through(grid)
    errs = {}
    for label, integrator, tol in (
            ("linear", meray.vtkMERayVolumeMapper.LINEAR_INTEGRATOR, EXACT_TOL),
            ("preint", meray.vtkMERayVolumeMapper.PREINTEGRATED_INTEGRATOR,
             PREINTEGRATED_TOL)):
        m = make_mapper(grid, integrator, meray.vtkMERayVolumeMapper.EME, 1, interpolation)
        whole = render(m, prop, cam)
        assert whole[..., 3].max() > 0.3, "scene framing"
        errs[label] = np.abs(composite(m, prop, cam, boxes(cx, cy)) - whole).max()
        if scene == "mixed-native":
            tol = NATIVE_TOL
        assert errs[label] <= tol, f"{label}: max |composite - whole| {errs[label]:.2e}; tol {tol}"
    figures(f"C boxes {scene}", f"{grid.GetNumberOfCells()} cells, 4 boxes: max |composite - "
            f"whole| linear {errs['linear']:.1e}, preint {errs['preint']:.1e}")


def test04_clip_box_outside_gives_nothing(delaunay, tools):
    """A box beside the mesh: nothing is integrated (transparent image), and RayClipping off
    renders the whole again."""
    lo, hi = scalar_range(delaunay)
    prop = tools.make_property((lo, hi), 1.0, 0.8)
    cam = below_cuts_camera(delaunay)
    m = make_mapper(delaunay, meray.vtkMERayVolumeMapper.LINEAR_INTEGRATOR,
                    meray.vtkMERayVolumeMapper.EME, 1)
    whole = render(m, prop, cam)
    empty = render(m, prop, cam, (100.0, 200.0, -INF, INF, -INF, INF))
    assert np.abs(empty).max() == 0.0, "a box beside the mesh integrates nothing"
    assert np.array_equal(render(m, prop, cam), whole), "clipping off: the whole again"


def test05_byte_images_of_three_regions(limb, tools, figures):
    """Where a ray crosses three regions (an oblique view of the limb cut in x, and its lower
    half in y, as ParaView's k-d tree cuts it for 3 ranks), the regions' images composited in
    float equal the whole within PREINTEGRATED_TOL (each pixel in the region order that fits it
    best: its ray's order; a wrong clip fits in no order); rounded to bytes and composited in bytes (rounding
    after every step, as a compositor of byte images does at best), within 2/255 of the whole
    image rounded (measured 2); with an integer over that truncates, as a byte compositor may,
    within 3/255. So the 3/255 ParaView shows at 3 ranks on 34 pixels of the limb
    (docs/paraview.md) is its compositing's, not the rays'."""
    from vtkmodules.vtkFiltersCore import vtkCellDataToPointData

    to_points = vtkCellDataToPointData()
    to_points.SetInputData(limb)
    to_points.Update()
    grid = to_points.GetOutput()
    grid.GetPointData().SetActiveScalars("chem_0")
    lo, hi = grid.GetPointData().GetArray("chem_0").GetRange()
    prop = tools.make_property((lo, hi), 1.0, tools.diagonal(grid.GetBounds()) / 6)
    cam = tools.camera(grid.GetBounds(), 30.0, 20.0, False)
    m = make_mapper(grid, meray.vtkMERayVolumeMapper.PREINTEGRATED_INTEGRATOR,
                    meray.vtkMERayVolumeMapper.EME, 1)
    m.SetScalarModeToUsePointFieldData()
    m.SelectScalarArray("chem_0")
    whole = render(m, prop, cam)
    cx, cy = cuts_through(grid, 0.5, 0.5)
    regions = [(-INF, cx, -INF, cy, -INF, INF), (-INF, cx, cy, INF, -INF, INF),
               (cx, INF, -INF, INF, -INF, INF)]
    parts = [render(m, prop, cam, box) for box in regions]
    to_bytes = lambda x: np.floor(np.clip(x, 0.0, 1.0) * 255.0 + 0.5) / 255.0  # noqa: E731
    # Each pixel's regions in its ray's order: the order whose float composite is the whole.
    best_float = np.full(whole.shape[:2], np.inf)
    best_bytes, best_truncated = np.zeros_like(whole), np.zeros_like(whole)
    for order in itertools.permutations(range(3)):
        acc, acc_bytes, acc_truncated = (np.zeros_like(whole) for _ in range(3))
        for k in reversed(order):
            acc = over(parts[k], acc)
            acc_bytes = to_bytes(over(to_bytes(parts[k]), acc_bytes))
            # An integer over that truncates, dst * (255 - src_a) / 255 + src, in bytes.
            src = to_bytes(parts[k]) * 255.0
            acc_truncated = np.floor(acc_truncated * (255.0 - src[..., 3:4]) / 255.0) + src
        err = np.abs(acc - whole).max(axis=-1)
        better = err < best_float
        best_float = np.where(better, err, best_float)
        best_bytes = np.where(better[..., None], acc_bytes, best_bytes)
        best_truncated = np.where(better[..., None], acc_truncated, best_truncated)
    three = int((np.stack([p[..., 3] > 1e-3 for p in parts]).sum(axis=0) == 3).sum())
    byte_err = np.abs(best_bytes - to_bytes(whole)).max() * 255.0
    truncated_err = np.abs(best_truncated - to_bytes(whole) * 255.0).max()
    figures("C three regions in bytes", f"{three} pixels see three regions: float composite "
            f"{best_float.max():.1e}, byte composite {byte_err:.0f}/255 off the whole "
            f"({truncated_err:.0f}/255 with a truncating integer over)")
    assert three > 20, f"{three} pixels whose ray crosses three regions: the view's framing"
    assert best_float.max() <= PREINTEGRATED_TOL, f"float composite {best_float.max():.2e}"
    assert byte_err <= 2.0 + 1e-6, f"byte composite {byte_err:.2f}/255; tolerance 2/255"
    assert truncated_err <= 3.0, f"truncating composite {truncated_err:.0f}/255"
