"""Edits of the input's arrays in place that call no Modified() (issue 25 item 4).

The mapper reads the grid's connectivity, offsets, cell types, points and scalars in place and
keeps what it derived from them between frames. VTK 9.1's vtkCellArray::ReplaceCellAtId,
SetValue and writes through NumPy views bump no modification time, so a cache judged by times
alone read point ids the topology was not built from: a segfault. Each edit here must give the
picture a fresh mapper gives of the edited grid (tolerance 0), or a clear error, and a warning
that names what changed.
"""

import subprocess
import sys

import numpy as np
import pytest

import meray
from meray.vtkcompat import cell_types_array
from meray.options import MODES
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

SIZE = 64

LITERAL = """
import meray
grid = meray.data.rt_analytic(10)
m = meray.vtkMERayVolumeMapper()
m.SetInputData(grid)
m.SetMode(meray.vtkMERayVolumeMapper.{mode})
lo, hi = grid.GetPointData().GetScalars().GetRange()
prop = meray.transfer_property([(lo, (1, 1, 1)), (hi, (1, 1, 1))], [(lo, 0.0), (hi, 1.0)], 5.0)
vol = meray.make_volume(m, prop)
cam = meray.fit_camera(grid.GetBounds())
meray.render_array(m, vol, cam, 64, 64)
grid.GetCells().ReplaceCellAtId(0, 4, [0, 1, 2, 10**9])
try:
    meray.render_array(m, vol, cam, 64, 64)
    print("RENDERED")
except meray.MERayError as error:
    print("ERROR", error)
grid.GetCells().ReplaceCellAtId(0, 4, [0, 1, 2, 3])
grid.Modified()
print("AGAIN", float(meray.render_array(m, vol, cam, 64, 64)[..., 3].max()))
"""


def copy_of(grid):
    out = vtkUnstructuredGrid()
    out.DeepCopy(grid)
    return out


class Scene:
    """A grid, a mapper that has rendered it once, and the warnings the mapper gave."""

    def __init__(self, grid, mode):
        self.grid = grid
        self.mode = mode
        lo, hi = grid.GetPointData().GetScalars().GetRange()
        self.prop = meray.transfer_property([(lo, (1, 0.5, 0.2)), (hi, (0.2, 0.5, 1))],
                                            [(lo, 0.0), (hi, 1.0)], 2.0)
        self.cam = meray.fit_camera(grid.GetBounds(), azimuth=30.0, elevation=20.0)
        self.mapper = self.new_mapper()
        self.warnings = []

        @calldata_type(VTK_STRING)
        def on_warning(obj, event, text):
            self.warnings.append(text)

        self.mapper.AddObserver(vtkCommand.WarningEvent, on_warning)
        self.render(self.mapper)

    def new_mapper(self):
        m = meray.vtkMERayVolumeMapper()
        m.SetInputData(self.grid)
        m.SetMode(MODES[self.mode])
        return m

    def render(self, mapper):
        return meray.render_array(mapper, meray.make_volume(mapper, self.prop), self.cam, SIZE, SIZE)

    def check_follows_edit(self, what):
        """The kept mapper's picture equals a fresh one's, and it warned naming `what`."""
        kept = self.render(self.mapper)
        fresh = self.render(self.new_mapper())
        assert (fresh[..., 3] > 0.01).sum() > 500, "the view must cover > 500 pixels"
        assert np.array_equal(kept, fresh), (
            f"max |kept - fresh| = {float(np.abs(kept - fresh).max()):.3g}; tolerance 0")
        unmodified = [w for w in self.warnings if "without a Modified() call" in w]
        assert len(unmodified) == 1 and what in unmodified[0], self.warnings
        self.warnings.clear()
        again = self.render(self.mapper)
        assert np.array_equal(again, kept) and not self.warnings, \
            f"an unchanged grid warns no more: {self.warnings}"


@pytest.mark.parametrize("mode", ["ME", "EME"])
def test01_replaced_cell_out_of_range_is_an_error(mode):
    """The issue's literal case: render, ReplaceCellAtId(0, [0, 1, 2, 10**9]), render again
    segfaulted (exit 139). Now the edit is seen, the topology rebuilt and the point id out of
    range refused; once the cell is put back the same mapper renders."""
    result = subprocess.run([sys.executable, "-c", LITERAL.format(mode=mode)],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, f"exit {result.returncode}:\n{result.stderr[-2000:]}"
    lines = result.stdout.splitlines()
    assert any(line.startswith("ERROR bad mesh: cell 0 refers to point 1000000000") for line in lines), lines
    assert "cell connectivity of the input grid changed without a Modified() call" in result.stderr
    again = next(line for line in lines if line.startswith("AGAIN"))
    assert float(again.split()[1]) > 0.1, "the mapper renders once the cell is valid again"


@pytest.mark.parametrize("mode", ["ME", "EME"])
def test02_replaced_cell_in_range_is_rendered_as_edited(mode):
    """Two cells far apart swapped by ReplaceCellAtId: the same tetrahedra in another order, a
    new topology; the picture is the edited grid's."""
    scene = Scene(copy_of(meray.data.rt_analytic(10)), mode)
    cells = scene.grid.GetCells()
    connectivity = vtk_to_numpy(cells.GetConnectivityArray())
    far = scene.grid.GetNumberOfCells() // 2
    a, b = connectivity[0:4].copy(), connectivity[4 * far:4 * far + 4].copy()
    cells.ReplaceCellAtId(0, 4, [int(v) for v in b])
    cells.ReplaceCellAtId(far, 4, [int(v) for v in a])
    scene.check_follows_edit("cell connectivity")


def _stretch(points):
    points[:, 0] *= 1.5


def _mirror(points):
    # Found by review: every x and y negated flips bit 63 of an even number of words, which a
    # plain sum of the words never saw (the frame stayed the old one, 0.98 off).
    points[:, 0] *= -1.0
    points[:, 1] *= -1.0


@pytest.mark.parametrize("edit", [_stretch, _mirror], ids=["stretch", "mirror"])
@pytest.mark.parametrize("mode", ["ME", "EME"])
def test03_points_written_through_numpy(mode, edit):
    """Points moved through a NumPy view of the (double) coordinates (no Modified()):
    transformed from the new coordinates, as a fresh mapper does, not from the kept checks."""
    from vtkmodules.vtkCommonCore import vtkPoints

    grid = copy_of(meray.data.rt_analytic(10))
    doubles = vtkPoints()
    doubles.SetDataTypeToDouble()
    doubles.DeepCopy(grid.GetPoints())
    grid.SetPoints(doubles)
    scene = Scene(grid, mode)
    edit(vtk_to_numpy(scene.grid.GetPoints().GetData()))
    scene.check_follows_edit("point coordinates")


@pytest.mark.parametrize("mode", ["ME", "EME"])
def test04_scalars_written_through_numpy(mode):
    """Scalars changed through a NumPy view: the picture is the new field's."""
    scene = Scene(copy_of(meray.data.rt_analytic(10)), mode)
    values = vtk_to_numpy(scene.grid.GetPointData().GetScalars())
    values[:] = values[::-1].copy()
    scene.check_follows_edit("scalars")


def test05_scalars_written_nan_through_numpy():
    """A NaN written into the scalars through a NumPy view is refused as it is when the
    array is new, not integrated."""
    scene = Scene(copy_of(meray.data.rt_analytic(10)), "EME")
    vtk_to_numpy(scene.grid.GetPointData().GetScalars())[5] = np.nan
    with pytest.raises(meray.MERayError, match="NaN or infinite"):
        scene.render(scene.mapper)


@pytest.mark.parametrize("mode", ["ME", "EME"])
def test06_cell_types_and_offsets_of_a_mixed_grid(mode):
    """A grid of every linear cell (meray.data.mixed_box, 64-bit ids: used in place): a cube
    hexahedron made a voxel (type 12 -> 11, its corners put in voxel order) through NumPy views
    of the types and the connectivity renders as the edited grid; offsets then moved past the
    connectivity are refused, never read."""
    grid = meray.data.mixed_box(3, warp=0.0)
    scene = Scene(grid, mode)
    types = vtk_to_numpy(cell_types_array(grid))
    cell = int(np.flatnonzero(types == 12)[0])
    offsets = vtk_to_numpy(grid.GetCells().GetOffsetsArray())
    connectivity = vtk_to_numpy(grid.GetCells().GetConnectivityArray())
    corners = connectivity[offsets[cell]:offsets[cell] + 8]
    corners[:] = corners[[0, 1, 3, 2, 4, 5, 7, 6]].copy()
    types[cell] = 11
    scene.check_follows_edit("cell types")
    offsets[1:] += 10**6
    with pytest.raises(meray.MERayError, match="cell array is damaged: its cells end at offset"):
        scene.render(scene.mapper)
    assert any("cell offsets" in w for w in scene.warnings), scene.warnings
