"""Empty-space skipping through the VTK mapper: the same image with fewer cells walked, the
visible cells counted independently, what each frame recomputes, and unclamped opacity
functions (zero outside their nodes, as vtkPiecewiseFunction::ClampingOff)."""

import numpy as np

import meray
from meray import bench
from meray.options import MODES
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction


def render(mapper, prop, camera, size, path_length=False):
    volume = meray.make_volume(mapper, prop)
    return meray.render_array(mapper, volume, camera, size, size, path_length=path_length)


def sparse10_property(grid):
    centre, half = bench.sparse10_tent(grid)
    lo, hi = grid.GetScalarRange()
    colors = [(lo, (0.1, 0.2, 0.9)), (0.5 * (lo + hi), (0.9, 0.9, 0.9)), (hi, (0.9, 0.4, 0.1))]
    opacity = [(lo, 0.0), (centre - half, 0.0), (centre, 1.0), (centre + half, 0.0), (hi, 0.0)]
    diag = np.linalg.norm(np.subtract(grid.GetBounds()[1::2], grid.GetBounds()[0::2]))
    return meray.transfer_property(colors, opacity, 0.02 * diag), centre, half


def test01_sparse_function_same_image_fewer_steps(combustion, figures):
    prop, centre, half = sparse10_property(combustion)
    # Visible, counted here: cells whose scalar range meets the tent's open support.
    lo, hi = bench.cell_scalar_ranges(combustion)
    expected = int(np.sum((hi > centre - half) & (lo < centre + half)))
    cells = combustion.GetNumberOfCells()
    assert 0.08 * cells <= expected <= 0.12 * cells
    camera = meray.fit_camera(combustion.GetBounds(), azimuth=30, elevation=20)
    images, steps = {}, {}
    for mode in ("EME", "ME"):
        for skip in (0, 1):
            m = meray.vtkMERayVolumeMapper()
            m.SetInputData(combustion)
            m.SetMode(MODES[mode])
            m.SetSkipEmptyCells(skip)
            m.SetIntegratorToLinear()
            m.SetMaximumOpacity(1.0)
            images[mode, skip] = render(m, prop, camera, 160)
            steps[mode, skip] = m.GetLastStepCount()
            assert m.GetLastLostRayCount() == 0
            assert m.GetLastMissingRayCount() == 0
            assert m.GetLastVisibleCellCount() == (expected if skip else -1)
            assert m.GetLastFrameRebuiltVisibleCells() == bool(skip)
    for mode in ("EME", "ME"):
        assert np.abs(images[mode, 1] - images[mode, 0]).max() <= 1e-6
        assert steps[mode, 0] >= 3 * steps[mode, 1]
    assert np.array_equal(images["ME", 1], images["EME", 1])
    assert (images["EME", 1][..., 3] > 0.01).sum() > 1000  # not a blank picture (1,482 here)
    figures("sparse10 combustion 160^2", f"{expected:,} of {cells:,} cells visible, steps "
            f"{steps['EME', 0]:,} -> {steps['EME', 1]:,}")


def test02_what_each_frame_recomputes(combustion):
    prop, _, _ = sparse10_property(combustion)
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(combustion)
    volume = meray.make_volume(m, prop)
    camera = meray.fit_camera(combustion.GetBounds(), azimuth=30, elevation=20)
    meray.render_array(m, volume, camera, 64, 64)
    assert m.GetLastFrameRebuiltVisibleCells()
    first = m.GetLastVisibleCellCount()
    camera.Azimuth(5)
    meray.render_array(m, volume, camera, 64, 64)
    assert not m.GetLastFrameRebuiltVisibleCells() and m.GetLastVisibleCellCount() == first
    # A wider opacity function: recomputed, more cells.
    opacity = prop.GetScalarOpacity()
    lo, hi = combustion.GetScalarRange()
    opacity.AddPoint(lo + 0.1 * (hi - lo), 0.5)
    meray.render_array(m, volume, camera, 64, 64)
    assert m.GetLastFrameRebuiltVisibleCells() and m.GetLastVisibleCellCount() > first
    # Path lengths are geometric: every cell is walked.
    _, lengths = meray.render_array(m, volume, camera, 64, 64, path_length=True)
    assert m.GetLastVisibleCellCount() == -1 and lengths.max() > 0
    # Skipping off: every cell, the mask released.
    m.SetSkipEmptyCells(0)
    meray.render_array(m, volume, camera, 64, 64)
    assert m.GetLastVisibleCellCount() == -1


def test03_unclamped_opacity_is_zero_outside_its_nodes(tools):
    # Regression: with ClampingOff the opacity of scalars below the function's first node is
    # zero (vtkPiecewiseFunction.GetValue), but the merged colour/opacity table ramped it
    # linearly from the colour node at 0 up to the opacity node at 0.4, so this box, whose
    # scalars all lie in [0, 0.3], was drawn half opaque instead of not at all.
    grid = meray.data.tetrahedralise(_ramp_box(4, 0.0, 0.3))
    reference = vtkPiecewiseFunction()
    reference.AddPoint(0.4, 1.0)
    reference.AddPoint(0.6, 1.0)
    reference.ClampingOff()
    assert reference.GetValue(0.2) == 0.0
    camera = meray.fit_camera(grid.GetBounds(), azimuth=20, elevation=10)
    for clamping, covered in ((False, 0), (True, 64 * 64 // 4)):
        prop = tools.make_property((0.0, 1.0), 1.0, 1.0)
        opacity = prop.GetScalarOpacity()
        opacity.RemoveAllPoints()
        opacity.AddPoint(0.4, 1.0)
        opacity.AddPoint(0.6, 1.0)
        opacity.SetClamping(clamping)
        for skip in (0, 1):
            m = meray.vtkMERayVolumeMapper()
            m.SetInputData(grid)
            m.SetSkipEmptyCells(skip)
            image = render(m, prop, camera, 64)
            assert m.GetLastLostRayCount() == 0
            assert m.GetLastMissingRayCount() == 0
            n = int((image[..., 3] > 0).sum())
            assert (n == 0) if covered == 0 else (n >= covered), (clamping, skip, n)
            if not clamping and skip:
                assert m.GetLastVisibleCellCount() == 0


def _ramp_box(cells, lo, hi):
    from vtkmodules.vtkCommonDataModel import vtkImageData

    image = vtkImageData()
    image.SetDimensions(cells + 1, cells + 1, cells + 1)
    image.SetSpacing(1.0 / cells, 1.0 / cells, 1.0 / cells)
    x = np.tile(np.linspace(lo, hi, cells + 1), (cells + 1) ** 2)
    values = numpy_to_vtk(x.astype(np.float64), deep=True)
    values.SetName("ramp")
    image.GetPointData().SetScalars(values)
    return image
