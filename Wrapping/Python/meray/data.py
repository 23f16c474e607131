"""Datasets meray ships or generates: the NASA combustion chamber, the limb mesh, analytic grids.

Every loader returns a ``vtkUnstructuredGrid`` with active scalars. Paths default to the
repository's ``Data/`` folder (``MERAY_DATA`` overrides it).
"""

import os

from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid
from vtkmodules.vtkFiltersCore import vtkAppendFilter
from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter
from vtkmodules.vtkImagingCore import vtkImageCast, vtkRTAnalyticSource
from vtkmodules.vtkIOLegacy import vtkUnstructuredGridReader
from vtkmodules.vtkIOParallel import vtkMultiBlockPLOT3DReader
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader


def data_dir():
    """The folder holding meray's bundled datasets."""
    env = os.environ.get("MERAY_DATA")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    # build/lib/python3/dist-packages/meray -> repository root, or an installed prefix.
    for up in (4, 5, 3):
        candidate = os.path.join(here, *([os.pardir] * up), "Data")
        if os.path.isfile(os.path.join(candidate, "combxyz.bin")):
            return os.path.normpath(candidate)
    raise FileNotFoundError("meray's Data/ folder was not found; set MERAY_DATA")


def _unstructured_output(algorithm, dataset):
    """Runs a dataset -> vtkUnstructuredGrid filter and returns a detached copy of its output."""
    algorithm.SetInputData(dataset)
    algorithm.Update()
    out = vtkUnstructuredGrid()
    out.ShallowCopy(algorithm.GetOutput())
    return out


def tetrahedralise(dataset, tetrahedra_only=False):
    """Any VTK dataset split into tetrahedra (vtkDataSetTriangleFilter); with
    ``tetrahedra_only`` lower-dimensional cells are dropped instead of triangulated."""
    tri = vtkDataSetTriangleFilter()
    tri.SetTetrahedraOnly(bool(tetrahedra_only))
    return _unstructured_output(tri, dataset)


def _as_unstructured(dataset):
    return _unstructured_output(vtkAppendFilter(), dataset)


def combustion_chamber(tetrahedra=True, scalar_function=100):
    """The NASA combustion chamber (57 x 33 x 25 PLOT3D block), Density by default.

    With ``tetrahedra`` (default) it is split by vtkDataSetTriangleFilter: 47,025 points and
    215,040 tetrahedra (the thesis' Table 3); otherwise the 43,008 hexahedra as they are.
    """
    folder = data_dir()
    reader = vtkMultiBlockPLOT3DReader()
    reader.SetXYZFileName(os.path.join(folder, "combxyz.bin"))
    reader.SetQFileName(os.path.join(folder, "combq.bin"))
    reader.SetScalarFunctionNumber(scalar_function)
    reader.Update()
    block = reader.GetOutput().GetBlock(0)
    return tetrahedralise(block) if tetrahedra else _as_unstructured(block)


def limb():
    """The limb tetrahedral mesh: 10,926 points, 58,977 tetrahedra, cell scalars ``chem_0``."""
    return read_grid(os.path.join(data_dir(), "limb_ugrid.vtk"))


def rt_analytic(n=60, tetrahedra=True):
    """vtkRTAnalyticSource on an n^3-cell grid, tetrahedralised (5 tets per cube: n = 60 gives
    1,080,000 tetrahedra, the size of the thesis' Delta Wing)."""
    half = n // 2
    source = vtkRTAnalyticSource()
    source.SetWholeExtent(-half, n - half, -half, n - half, -half, n - half)
    cast = vtkImageCast()
    cast.SetInputConnection(source.GetOutputPort())
    cast.SetOutputScalarTypeToFloat()
    cast.Update()
    image = cast.GetOutput()
    return tetrahedralise(image) if tetrahedra else _as_unstructured(image)


def read_grid(path):
    """Reads a ``.vtu`` or legacy ``.vtk`` unstructured grid; raises ValueError when it cannot."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such file: {path}")
    lower = path.lower()
    if lower.endswith(".vtu"):
        reader = vtkXMLUnstructuredGridReader()
        reader.SetFileName(path)
        reader.Update()
        grid = reader.GetOutput()
    elif lower.endswith(".vtk"):
        reader = vtkUnstructuredGridReader()
        reader.SetFileName(path)
        if not reader.IsFileUnstructuredGrid():
            raise ValueError(f"{path} is not a legacy VTK unstructured grid")
        reader.Update()
        grid = reader.GetOutput()
    else:
        raise ValueError(f"{path}: expected a .vtu or .vtk unstructured grid")
    if grid is None or grid.GetNumberOfCells() == 0:
        raise ValueError(f"{path}: no cells could be read")
    out = vtkUnstructuredGrid()
    out.ShallowCopy(grid)
    return out
