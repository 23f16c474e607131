"""A time series on one mesh (a CFD run's output) renders each step without rebuilding the
topology: a reader hands the mapper new arrays every step, and the mapper keeps its topology
when they hold the same cells (their fingerprints), reading the new arrays from then on.

Every image is compared with a fresh mapper's image of the same step (tolerance 0: the kept
topology is the one a rebuild makes).
"""

import gc
import os

import numpy as np
import pytest
import vtk

import meray
import oracle_scenes
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.util.vtkConstants import VTK_STRING

SIZE = 48
SERIES = os.path.join(meray.data.data_dir(), "external", "openfoam-tjunction-series")


def render(mapper, grid_range, camera, unit=0.01):
    volume = meray.make_volume(mapper, meray.default_property(grid_range, unit_distance=unit))
    image = meray.render_array(mapper, volume, camera, SIZE, SIZE)
    return image, meray.frame_statistics(mapper)


def fresh(grid, array, grid_range, camera, unit=0.01):
    copy = vtk.vtkUnstructuredGrid()
    copy.DeepCopy(grid)
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(copy)
    if array:
        m.SetScalarModeToUsePointFieldData()
        m.SelectScalarArray(array)
    return render(m, grid_range, camera, unit)[0]


def test01_openfoam_time_series_keeps_the_topology(tmp_path):
    from vtkmodules.vtkIOGeometry import vtkOpenFOAMReader

    reader = vtkOpenFOAMReader()
    reader.SetFileName(os.path.join(SERIES, "system", "controlDict"))
    reader.UpdateInformation()
    reader.EnableAllPointArrays()
    times = vtk_to_numpy(reader.GetTimeValues()).tolist()
    assert times == pytest.approx([0.0, 0.01, 0.02, 0.03, 0.04, 0.05]), times
    merge = meray.vtkMERayMergeBlocks()
    merge.SetInputConnection(reader.GetOutputPort())
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputConnection(merge.GetOutputPort())
    mapper.SetScalarModeToUsePointFieldData()
    mapper.SelectScalarArray("s")  # the passive scalar the flow carries in
    merge.UpdateTimeStep(times[-1])
    grid_range = merge.GetOutput().GetPointData().GetArray("s").GetRange()
    camera = meray.fit_camera(merge.GetOutput().GetBounds(), azimuth=30, elevation=20)
    turned = meray.fit_camera(merge.GetOutput().GetBounds(), azimuth=50, elevation=20)
    warnings = watch_warnings(mapper)
    images, cells = [], set()
    for step, t in enumerate(times):
        merge.UpdateTimeStep(t)
        grid = merge.GetOutput()
        cells.add(id(grid.GetCells().GetConnectivityArray()))
        image, stats = render(mapper, grid_range, camera)
        assert stats["rebuilt_topology"] is (step == 0), (
            f"t = {t}: rebuilt the topology: {stats['rebuilt_topology']} (only the first step may)")
        assert stats["lost_rays"] == 0 and stats["missing_rays"] == 0, stats
        want = fresh(grid, "s", grid_range, camera)
        assert np.array_equal(image, want), (
            f"t = {t}: max |kept - fresh| {np.abs(image - want).max():.3g} (tolerance 0)")
        # The step seen again from another view (the camera turned between time steps).
        again, stats = render(mapper, grid_range, turned)
        assert stats["rebuilt_topology"] is False, f"t = {t}: the second view rebuilt"
        assert np.array_equal(again, fresh(grid, "s", grid_range, turned)), f"t = {t}"
        images.append(image)
    # (t = 0 warns that its constant scalar renders blank: true, and not about the cells.)
    assert not [w for w in warnings if "without a Modified() call" in w], warnings
    # The kept topology judged by the exact oracle on the last step's grid: its path lengths
    # (no early termination, so each is the whole chord), 1e-9 of the diagonal.
    mapper.SetMaximumOpacity(1.0)
    volume = meray.make_volume(mapper, meray.default_property(grid_range, unit_distance=0.01))
    _, length = meray.render_array(mapper, volume, camera, SIZE, SIZE, path_length=True)
    assert meray.frame_statistics(mapper)["rebuilt_topology"] is False
    j, unbalanced = oracle_scenes.judge_lengths(merge.GetOutput(), camera, length,
                                                mapper.GetRayOffset(), str(tmp_path))
    assert j.covered > 100, j.summary()  # the T-junction covers 160 of 48² here
    assert unbalanced == 0 and j.wrong == 0 and j.missing == 0 and j.spurious == 0, j.summary()
    assert len(cells) > 1, "the reader gave one connectivity array for every step: no new arrays"
    change = max(np.abs(images[k] - images[0]).max() for k in range(1, len(images)))
    assert change > 0.05, f"the steps' images must differ: max change {change:.3g}"


def _render_pair(first, second, unit=1.0):
    """Renders `first`, then `second` through the same mapper: its image and record, and a
    fresh mapper's image of `second`."""
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(first)
    grid_range = first.GetPointData().GetScalars().GetRange()
    camera = meray.fit_camera(first.GetBounds(), azimuth=25, elevation=15)
    render(m, grid_range, camera, unit)
    m.SetInputData(second)
    image, stats = render(m, grid_range, camera, unit)
    return image, stats, fresh(second, None, grid_range, camera, unit)


def watch_warnings(mapper):
    """The list the mapper's warnings are appended to from now on."""
    warnings = []

    @calldata_type(VTK_STRING)
    def on_warning(obj, event, text):
        warnings.append(text)

    mapper.AddObserver(vtk.vtkCommand.WarningEvent, on_warning)
    return warnings


def copy_of(grid):
    out = vtk.vtkUnstructuredGrid()
    out.DeepCopy(grid)
    return out


def test02_other_cells_rebuild():
    """Same numbers of points and cells, other connectivity (the cells in reverse order)."""
    grid = meray.data.rt_analytic(6)
    other = copy_of(grid)
    ids = vtk_to_numpy(other.GetCells().GetConnectivityArray())
    ids[:] = ids.reshape(-1, 4)[::-1].ravel()
    other.GetCells().Modified()
    image, stats, want = _render_pair(grid, other)
    assert stats["rebuilt_topology"] is True
    assert np.array_equal(image, want), np.abs(image - want).max()


def test03_released_arrays_are_not_read():
    """The first grid is released and its memory overwritten: the kept topology reads the
    second grid's arrays."""
    grid = meray.data.rt_analytic(10)
    second = copy_of(grid)
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    grid_range = grid.GetPointData().GetScalars().GetRange()
    camera = meray.fit_camera(grid.GetBounds(), azimuth=25, elevation=15)
    before, _ = render(m, grid_range, camera, 1.0)
    m.SetInputData(second)
    del grid
    gc.collect()
    junk = [np.full(1 << 16, 7, dtype=np.int64) for _ in range(64)]  # reuse the freed pages
    image, stats = render(m, grid_range, camera, 1.0)
    del junk
    assert stats["rebuilt_topology"] is False, stats["rebuilt_topology"]
    assert np.array_equal(image, before), np.abs(image - before).max()
    assert np.array_equal(image, fresh(second, None, grid_range, camera, 1.0))


@pytest.mark.parametrize("kind", ["32-bit ids", "collapsed hexahedra"])
def test04_copied_cells_are_kept_too(kind):
    """Cells meray copies (32-bit connectivity, collapsed cells) keep their topology as well."""
    if kind == "32-bit ids":
        grid = meray.data.rt_analytic(6)
        grid.GetCells().ConvertTo32BitStorage()
    else:
        grid = meray.data.mixed_box(4)
        types = vtk_to_numpy(grid.GetCellTypesArray())
        hexes = np.flatnonzero(types == vtk.VTK_HEXAHEDRON)
        assert hexes.size > 0
        ids = vtk_to_numpy(grid.GetCells().GetConnectivityArray())
        offsets = vtk_to_numpy(grid.GetCells().GetOffsetsArray())
        first = offsets[hexes[0]]
        ids[first + 3], ids[first + 7] = ids[first + 2], ids[first + 6]  # a wedge
        grid.GetCells().Modified()
    second = copy_of(grid)
    if kind == "32-bit ids":
        second.GetCells().ConvertTo32BitStorage()
    image, stats, want = _render_pair(grid, second)
    assert stats["rebuilt_topology"] is False, kind
    assert np.array_equal(image, want), (kind, np.abs(image - want).max())


def test05_polyhedra_rebuild():
    """Polyhedra are split by their face streams, which the topology's fingerprints do not
    cover: a new grid of them rebuilds."""
    dual = meray.data.read_grid(os.path.join(meray.data.data_dir(), "external",
                                             "openfoam-tjunction-dual"))
    points = vtk_to_numpy(dual.GetPoints().GetData())
    z = vtk.vtkDoubleArray()
    z.SetName("z")
    for value in points[:, 2]:
        z.InsertNextValue(float(value))
    dual.GetPointData().SetScalars(z)
    image, stats, want = _render_pair(dual, copy_of(dual), unit=0.01)
    assert stats["rebuilt_topology"] is True
    assert np.array_equal(image, want), np.abs(image - want).max()


def test06_a_step_seen_again_keeps_its_topology_without_a_warning():
    """A step's grid rendered again from another view (turning the camera after stepping time):
    the topology kept from the first step stays, and no warning says the cells changed (the
    kept fingerprints named the first step's arrays, so the second frame of a step warned
    "the cell types of the input grid changed without a Modified() call")."""
    grid = meray.data.rt_analytic(6)
    second = copy_of(grid)
    m = meray.vtkMERayVolumeMapper()
    warnings = watch_warnings(m)
    grid_range = grid.GetPointData().GetScalars().GetRange()
    m.SetInputData(grid)
    render(m, grid_range, meray.fit_camera(grid.GetBounds(), azimuth=25, elevation=15), 1.0)
    m.SetInputData(second)
    for azimuth in (25, 40, 55):
        camera = meray.fit_camera(grid.GetBounds(), azimuth=azimuth, elevation=15)
        image, stats = render(m, grid_range, camera, 1.0)
        assert stats["rebuilt_topology"] is False, azimuth
        assert np.array_equal(image, fresh(second, None, grid_range, camera, 1.0)), azimuth
    assert not warnings, warnings
