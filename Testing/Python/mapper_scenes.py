"""What the vtkMERayVolumeMapper tests build alike: a mapper on a grid, its transfer function,
a window-less render, the meshes and views they share.

Why a module of its own: test_mapper, test_mapper_input, test_mapper_frames and
test_mapper_zbuffer each answer one question about the mapper, and their figures compare only
while they build mappers and scenes the same way; a test file importing another would tie
the two together, so that renaming or splitting one breaks the other.
"""

import numpy as np

import meray
from meray.options import MODES
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkUnstructuredGrid

SIZE = 256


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


MESHES = ["combustion", "limb"]
PROJECTIONS = ["parallel", "perspective"]
VIEWS = {"parallel": (35.0, 25.0), "perspective": (-40.0, 20.0)}
