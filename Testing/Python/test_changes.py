"""Regressions from the 2026-12-13 review of the glue: connectivity edited in place must rebuild
the topology, and a sample distance must not change the projection's aspect ratio."""

import os
import sys

import numpy as np

build = os.environ.get("MERAY_BUILD")
if build:
    sys.path.insert(0, os.path.join(build, "lib", "python3", "dist-packages"))

import meray  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonCore import vtkFloatArray  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkUnstructuredGrid  # noqa: E402
from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter  # noqa: E402
from vtkmodules.vtkRenderingCore import vtkCamera  # noqa: E402


def cube_grid(n=4, offset=(0.0, 0.0, 0.0)):
    """The unit cube split into n^3 cubes of 5 tets, constant point scalar 1."""
    image = vtkImageData()
    image.SetDimensions(n + 1, n + 1, n + 1)
    image.SetSpacing(1.0 / n, 1.0 / n, 1.0 / n)
    image.SetOrigin(*offset)
    tri = vtkDataSetTriangleFilter()
    tri.SetInputData(image)
    tri.Update()
    grid = vtkUnstructuredGrid()
    grid.DeepCopy(tri.GetOutput())
    scalars = vtkFloatArray()
    scalars.SetName("s")
    scalars.SetNumberOfTuples(grid.GetNumberOfPoints())
    scalars.Fill(1.0)
    grid.GetPointData().SetScalars(scalars)
    return grid


def render(mapper, volume, camera, width, height):
    rgba, lengths = vtkFloatArray(), vtkFloatArray()
    assert mapper.RenderToImage(volume, camera, width, height, rgba, lengths), \
        mapper.GetLastErrorMessage()
    return vtk_to_numpy(lengths).reshape(height, width)


def constant_volume(mapper):
    prop = meray.transfer_property([(0.0, (1, 1, 1)), (2.0, (1, 1, 1))], [(0.0, 1.0), (2.0, 1.0)])
    mapper.SetMaximumOpacity(1.0)
    return meray.make_volume(mapper, prop)


def test01_connectivity_edited_in_place_rebuilds_topology():
    grid = cube_grid()
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    volume = constant_volume(mapper)
    camera = vtkCamera()
    camera.SetParallelProjection(1)
    camera.SetPosition(0.3, 0.4, 5)
    camera.SetFocalPoint(0.5, 0.5, 0.5)
    camera.SetParallelScale(0.8)
    before = render(mapper, volume, camera, 64, 64)
    # Same cells, vertex order (v0,v1,v2,v3) -> (v1,v0,v3,v2): every face gets a new local index.
    conn = grid.GetCells().GetConnectivityArray()
    for c in range(grid.GetNumberOfCells()):
        a = [conn.GetValue(4 * c + k) for k in range(4)]
        for k, v in enumerate((a[1], a[0], a[3], a[2])):
            conn.SetValue(4 * c + k, v)
    conn.Modified()
    after = render(mapper, volume, camera, 64, 64)
    assert mapper.GetLastFrameRebuiltTopology()
    assert mapper.GetLastLostRayCount() == 0
    assert mapper.GetLastMissingRayCount() == 0
    # The same mesh: the same path lengths (float images, tolerance 1e-6).
    assert np.abs(after - before).max() <= 1e-6, np.abs(after - before).max()


def test02_sample_distance_keeps_the_aspect_ratio():
    # A unit cube centred at x = 3 in a 400 x 100 parallel view of half-height 1: 50 pixels
    # per unit, so its centre is at column 350. With ImageSampleDistance 3 the coarse image is
    # 133 x 33 (aspect 4.03, not 4): projected with that aspect the cube sat at column 348.9.
    grid = cube_grid(2, offset=(2.5, -0.5, 0.0))
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    volume = constant_volume(mapper)
    camera = vtkCamera()
    camera.SetParallelProjection(1)
    camera.SetPosition(0, 0, 5)
    camera.SetFocalPoint(0, 0, 0)
    camera.SetParallelScale(1.0)
    columns = np.arange(400) + 0.5
    for distance, tolerance in ((1.0, 0.05), (3.0, 0.75)):
        mapper.SetImageSampleDistance(distance)
        lengths = render(mapper, volume, camera, 400, 100)
        centre = (lengths.sum(axis=0) * columns).sum() / lengths.sum()
        assert abs(centre - 350.0) <= tolerance, (distance, centre)


def test03_auto_adjust_sample_distances(rt20, tools):
    # Interactive use: with a render window asking for 1000 frames per second (what an
    # interactor asks while the camera moves, scaled up so that even this small mesh is too
    # slow) the mapper casts fewer rays, within [min, max]; asked for a still frame it returns
    # to the minimum distance, every pixel.
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(rt20)
    mapper.AutoAdjustSampleDistancesOn()
    mapper.SetMaximumImageSampleDistance(6.0)
    prop = tools.make_property(rt20.GetPointData().GetScalars().GetRange(), 1.0, 5.0)
    win = tools.Window(200, 200)
    try:
        win.add_volume(mapper, prop)
        camera = tools.camera(rt20.GetBounds(), 30.0, 20.0, False)
        win.render(camera)
        assert mapper.GetLastImageSampleDistance() == 1.0
        full_rays = mapper.GetLastRayCount()
        win.window.SetDesiredUpdateRate(1000.0)
        distances, rays = [], []
        for step in range(4):
            camera.Azimuth(2.0)
            win.render(camera)
            distances.append(mapper.GetLastImageSampleDistance())
            rays.append(mapper.GetLastRayCount())
        assert all(1.0 < d <= 6.0 for d in distances[1:]), distances
        assert rays[-1] < full_rays / 2, (rays, full_rays)
        assert mapper.GetLastLostRayCount() == 0
        assert mapper.GetLastMissingRayCount() == 0
        win.window.SetDesiredUpdateRate(0.0001)
        win.render(camera)
        assert mapper.GetLastImageSampleDistance() == 1.0
        assert mapper.GetLastRayCount() >= full_rays * 0.9
        # Off, the set distance is used whatever the update rate.
        mapper.AutoAdjustSampleDistancesOff()
        mapper.SetImageSampleDistance(2.0)
        win.window.SetDesiredUpdateRate(1000.0)
        win.render(camera)
        assert mapper.GetLastImageSampleDistance() == 2.0
    finally:
        win.close()


def test04_render_to_image_updates_an_input_connection():
    """Found by the issue 25 audit: with SetInputConnection, RenderToImage never updated the
    pipeline (Render() in a window did): before any Update() it failed with "the input grid
    is empty", and after the source changed it returned the old picture. Now it updates the
    pipeline first, as Render() does: the picture follows the source (tolerance 0 against a
    mapper given the updated output)."""
    from vtkmodules.vtkImagingCore import vtkRTAnalyticSource

    source = vtkRTAnalyticSource()
    source.SetWholeExtent(-2, 2, -2, 2, -2, 2)
    tri = vtkDataSetTriangleFilter()
    tri.SetInputConnection(source.GetOutputPort())
    m = meray.vtkMERayVolumeMapper()
    m.SetInputConnection(tri.GetOutputPort())
    prop = meray.transfer_property([(37, (0, 0, 1)), (277, (1, 0.5, 0))], [(37, 0), (277, 1)], 1.0)
    volume = meray.make_volume(m, prop)
    camera = meray.fit_camera((-2, 2, -2, 2, -2, 2), 30, 20)

    def reference():
        tri.Update()
        grid = vtkUnstructuredGrid()
        grid.DeepCopy(tri.GetOutput())
        fresh = meray.vtkMERayVolumeMapper()
        fresh.SetInputData(grid)
        return meray.render_array(fresh, meray.make_volume(fresh, prop), camera, 64, 64)

    first = meray.render_array(m, volume, camera, 64, 64)  # no Update() anywhere before
    assert (first[..., 3] > 0.01).sum() > 500
    assert np.array_equal(first, reference())
    source.SetWholeExtent(-1, 1, -1, 1, -1, 1)
    smaller = meray.render_array(m, volume, camera, 64, 64)
    assert not np.array_equal(smaller, first), "the source changed: so does the picture"
    assert np.array_equal(smaller, reference())
