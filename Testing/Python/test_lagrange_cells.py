"""Lagrange cells of any order (issue 24 item 2), rendered without a flag as the linear cells of
their node lattice (Filters/vtkMERayLagrangeCells.h): hexahedra as p q r hexahedra, wedges as
p^2 r wedges, tetrahedra as p^3 tetrahedra.

Made here from linear meshes by placing the lattice nodes on the cells' own maps, shared along
faces as a mesher shares them: such a cell with straight edges is its linear cell, so the exact
oracle judges it against the linear mesh, and a linear field renders as the linear mesh's.
Bezier cells are cut into their control net, which is the cell where it is straight.
"""

import numpy as np
import pytest

import meray
import oracle_scenes
from conftest import cell_points, with_cells
from cell_scenes import grid_of
from cell_scenes import render
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkCommonDataModel import (
    vtkHigherOrderHexahedron, vtkHigherOrderTetra, vtkHigherOrderWedge, vtkUnstructuredGrid)

SIZE = 160
TETRA, HEXAHEDRON, WEDGE = 10, 12, 13
LAGRANGE = {TETRA: 71, HEXAHEDRON: 72, WEDGE: 73}
BEZIER = {TETRA: 78, HEXAHEDRON: 79, WEDGE: 80}
HEX_CORNERS = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1),
               (0, 1, 1)]


def lattice(kind, p):
    """(node index, parametric point) of a Lagrange cell of order p, in VTK's node order."""
    nodes = []
    if kind == HEXAHEDRON:
        for i in range(p + 1):
            for j in range(p + 1):
                for k in range(p + 1):
                    index = vtkHigherOrderHexahedron.PointIndexFromIJK(i, j, k, [p, p, p])
                    nodes.append((index, (i / p, j / p, k / p)))
    elif kind == WEDGE:
        for i in range(p + 1):
            for j in range(p + 1 - i):
                for k in range(p + 1):
                    index = vtkHigherOrderWedge.PointIndexFromIJK(i, j, k, [p, p, p])
                    nodes.append((index, (i / p, j / p, k / p)))
    else:
        for i in range(p + 1):
            for j in range(p + 1 - i):
                for k in range(p + 1 - i - j):
                    index = vtkHigherOrderTetra.Index([i, j, k, p - i - j - k], p)
                    nodes.append((index, (i / p, j / p, k / p)))
    return sorted(nodes)


def cell_map(kind, corners, r):
    """The linear cell's map at parametric point r."""
    x, y, z = r
    if kind == HEXAHEDRON:
        w = [(x if a else 1 - x) * (y if b else 1 - y) * (z if c else 1 - z)
             for a, b, c in HEX_CORNERS]
    elif kind == WEDGE:
        w = [(1 - x - y) * (1 - z), x * (1 - z), y * (1 - z), (1 - x - y) * z, x * z, y * z]
    else:
        w = [1 - x - y - z, x, y, z]
    return tuple(np.dot(w, corners))


def elevated(linear, p):
    """``linear`` (tetrahedra, hexahedra, wedges) as Lagrange cells of order p, nodes shared."""
    points = vtk_to_numpy(linear.GetPoints().GetData()).astype(np.float64)
    out_points, index, cells = [], {}, []
    for c in range(linear.GetNumberOfCells()):
        kind = linear.GetCellType(c)
        corners = points[cell_points(linear, c)]
        cell = []
        for _, r in lattice(kind, p):
            x = cell_map(kind, corners, r)
            key = tuple(round(v, 9) for v in x)
            if key not in index:
                index[key] = len(out_points)
                out_points.append(x)
            cell.append(index[key])
        cells.append((LAGRANGE[kind], cell))
    return grid_of(out_points, cells)


def linear_field(grid):
    pts = vtk_to_numpy(grid.GetPoints().GetData())
    s = vtkDoubleArray()
    s.SetName("s")
    for x in pts:
        s.InsertNextValue(float(x[0] + 2 * x[1] + 3 * x[2]))
    grid.GetPointData().SetScalars(s)
    return grid


def linear_mesh(kind):
    """A small warped-free mesh of one kind: the honeycomb's wedges, mixed_box's hexahedra
    (unwarped), VTK's tetrahedra of the honeycomb's wedges."""
    from vtkmodules.vtkFiltersExtraction import vtkExtractCellsByType
    from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter

    if kind == HEXAHEDRON:
        source = meray.data.mixed_box(2, warp=0.0)
    else:
        source = meray.data.honeycomb(2, 2)
    pick = vtkExtractCellsByType()
    pick.SetInputData(source)
    pick.AddCellType(HEXAHEDRON if kind == HEXAHEDRON else WEDGE)
    pick.Update()
    grid = pick.GetOutput()
    if kind == TETRA:
        split = vtkDataSetTriangleFilter()
        split.SetInputData(grid)
        split.TetrahedraOnlyOn()
        split.Update()
        grid = split.GetOutput()
    out = vtkUnstructuredGrid()
    out.DeepCopy(grid)
    return linear_field(out)


@pytest.mark.parametrize("order", [2, 3])
@pytest.mark.parametrize("kind", [HEXAHEDRON, WEDGE, TETRA], ids=["hexahedra", "wedges",
                                                                   "tetrahedra"])
def test01_straight_lagrange_cells_are_their_linear_cells(tmp_path, kind, order):
    """Lagrange cells of order 2 and 3 with straight edges: path lengths exact by the oracle on
    the linear mesh, the linear field's image the linear mesh's (1e-5), no lost or missing
    ray, and p^3 pieces a cell."""
    linear = linear_mesh(kind)
    grid = elevated(linear, order)
    camera = meray.fit_camera(linear.GetBounds(), 27.0, 19.0)
    m, image, length = render(grid, camera)
    _, reference, _ = render(linear, camera)
    j, unbalanced = oracle_scenes.judge_lengths(linear, camera, length, m.GetRayOffset(),
                                                str(tmp_path))
    assert j.covered > 1500 and unbalanced == 0 and j.wrong == 0 and j.missing == 0, j.summary()
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
    assert np.abs(image - reference).max() <= 1e-5
    n = linear.GetNumberOfCells()
    assert m.GetNumberOfSubdividedCellsOfType(LAGRANGE[kind]) == n
    assert m.GetNumberOfCellsOfType(kind) == n * order ** 3


@pytest.mark.parametrize("kind", [HEXAHEDRON, WEDGE, TETRA], ids=["hexahedra", "wedges",
                                                                   "tetrahedra"])
def test02_straight_bezier_cells_are_their_linear_cells(tmp_path, kind):
    """Bezier cells of order 2 whose control points sit on the lattice (a straight cell): their
    control net is the cell, exact by the oracle on the linear mesh."""
    linear = linear_mesh(kind)
    lagrange = elevated(linear, 2)
    grid = with_cells(lagrange, [(BEZIER[kind], cell_points(lagrange, c))
                                 for c in range(lagrange.GetNumberOfCells())])
    camera = meray.fit_camera(linear.GetBounds(), 27.0, 19.0)
    m, _, length = render(grid, camera)
    j, unbalanced = oracle_scenes.judge_lengths(linear, camera, length, m.GetRayOffset(),
                                                str(tmp_path))
    assert j.covered > 1500 and unbalanced == 0 and j.wrong == 0 and j.missing == 0, j.summary()
    assert m.GetNumberOfSubdividedCellsOfType(BEZIER[kind]) == linear.GetNumberOfCells()


def test03_command_line_says_what_it_did(tmp_path):
    """`meray render` of a .vtu of Lagrange hexahedra of order 3: the note line and no lost ray."""
    from conftest import meray_cli
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    path = tmp_path / "lagrange.vtu"
    w = vtkXMLUnstructuredGridWriter()
    w.SetFileName(str(path))
    w.SetInputData(elevated(linear_mesh(HEXAHEDRON), 3))
    assert w.Write() == 1
    result = meray_cli("render", path, "--size", "64x64", "-o", tmp_path / "lagrange.png")
    assert result.returncode == 0, result.stderr
    assert "Lagrange cells rendered as the linear cells of their node lattice" in result.stdout
    assert "lost rays: 0, missing rays: 0" in result.stdout, result.stdout
