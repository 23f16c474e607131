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


# The box with cavities tetgen_holes() meshes: [0, 2] x [0, 1] x [0, 1] minus two cubes.
_HOLE_BOXES = [(0.3, 0.3, 0.3, 0.7, 0.7, 0.7), (1.2, 0.2, 0.4, 1.7, 0.6, 0.8)]


def _box_poly_lines(boxes, holes):
    """A TetGen .poly file: the outer box and cavity boxes as quad facets, one hole point each."""
    nodes, facets = [], []
    order = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    for x0, y0, z0, x1, y1, z1 in boxes:
        base = len(nodes)
        for c in range(8):
            nodes.append((x1 if c & 1 else x0, y1 if c & 2 else y0, z1 if c & 4 else z0))
        facets.extend(tuple(base + k for k in f) for f in order)
    lines = [f"{len(nodes)} 3 0 0"]
    lines += [f"{i} {x!r} {y!r} {z!r}" for i, (x, y, z) in enumerate(nodes)]
    lines.append(f"{len(facets)} 0")
    for f in facets:
        lines += ["1 0", "4 " + " ".join(map(str, f))]
    lines.append(str(len(holes)))
    lines += [f"{i} {x!r} {y!r} {z!r}" for i, (x, y, z) in enumerate(holes)]
    lines.append("0")
    return lines


def tetgen_holes(max_volume=2e-5, cache_dir=None):
    """A TetGen mesh of the box [0,2]x[0,1]x[0,1] with two cube cavities (rays leave and
    re-enter the mesh), point scalar ``f = x + y z``: ~2/max_volume tetrahedra (2e-5: ~150k).

    Runs the ``tetgen`` command-line tool with fixed switches (``-pq1.5a<max_volume>Q``; TetGen
    is deterministic for a given input) in ``cache_dir`` (default a temporary folder) and reads
    its .node/.ele output. Raises FileNotFoundError without the tool."""
    import shutil
    import subprocess
    import tempfile

    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import VTK_TETRA, vtkCellArray

    tool = shutil.which("tetgen")
    if not tool:
        raise FileNotFoundError("the tetgen command-line tool was not found (apt install tetgen)")
    if not max_volume > 0:
        raise ValueError("max_volume must be positive")
    holes = [((b[0] + b[3]) / 2, (b[1] + b[4]) / 2, (b[2] + b[5]) / 2) for b in _HOLE_BOXES]
    boxes = [(0.0, 0.0, 0.0, 2.0, 1.0, 1.0)] + _HOLE_BOXES
    folder = cache_dir or tempfile.mkdtemp(prefix="meray-tetgen-")
    os.makedirs(folder, exist_ok=True)
    stem = os.path.join(folder, f"holes_{max_volume:g}")
    if not os.path.isfile(stem + ".1.ele"):
        with open(stem + ".poly", "w") as f:
            f.write("\n".join(_box_poly_lines(boxes, holes)) + "\n")
        subprocess.run([tool, f"-pq1.5a{max_volume:g}Q", stem + ".poly"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    node = np.loadtxt(stem + ".1.node", skiprows=1, comments="#", ndmin=2)
    ele = np.loadtxt(stem + ".1.ele", skiprows=1, comments="#", dtype=np.int64, ndmin=2)
    xyz = np.ascontiguousarray(node[:, 1:4])
    first = int(node[0, 0])  # .node numbering starts at 0 or 1
    tets = ele[:, 1:5] - first
    points = vtkPoints()
    points.SetData(numpy_to_vtk(xyz, deep=True))
    cells = vtkCellArray()
    offsets = np.arange(0, 4 * len(tets) + 1, 4, dtype=np.int64)
    cells.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True),
                  numpy_to_vtkIdTypeArray(np.ascontiguousarray(tets.reshape(-1)), deep=True))
    grid = vtkUnstructuredGrid()
    grid.SetPoints(points)
    grid.SetCells(VTK_TETRA, cells)
    scalars = numpy_to_vtk(np.ascontiguousarray(xyz[:, 0] + xyz[:, 1] * xyz[:, 2]), deep=True)
    scalars.SetName("f")
    grid.GetPointData().SetScalars(scalars)
    if cache_dir is None:
        shutil.rmtree(folder, ignore_errors=True)
    return grid
