"""Cells with repeated point ids (issue 24 item 4): rendered as the cells they collapse to, or
left out where they have no volume, with a warning that counts them.

FEA exporters write wedges and pyramids as hexahedra with repeated corners and tetrahedra as
collapsed wedges; VTK's tetrahedralisation can leave tetrahedra with a repeated point. One such
cell used to refuse the whole mesh (all but hexahedra collapsing to wedges or pyramids). The
picture must equal the same mesh written with the proper cell types: judged by the exact oracle
on that mesh, and against its image.
"""

import numpy as np
import pytest

import meray
from meray.vtkcompat import cell_types_array
import oracle_scenes
from cell_scenes import Warnings  # noqa: F401
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkIdList
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

SIZE = 160
TETRA, HEXAHEDRON, WEDGE, PYRAMID = 10, 12, 13, 14


def points_of(grid, c):
    ids = vtkIdList()
    grid.GetCellPoints(c, ids)
    return [ids.GetId(k) for k in range(ids.GetNumberOfIds())]


def rewritten(grid, write):
    """``grid`` with each cell replaced by ``write(type, ids)`` -> (type, ids)."""
    out = vtkUnstructuredGrid()
    out.SetPoints(grid.GetPoints())
    out.GetPointData().ShallowCopy(grid.GetPointData())
    for c in range(grid.GetNumberOfCells()):
        kind, ids = write(grid.GetCellType(c), points_of(grid, c))
        out.InsertNextCell(kind, len(ids), ids)
    return out


def as_exporters_write(kind, ids):
    """Pyramids and wedges as hexahedra, tetrahedra as wedges (the FEA exporters' habit)."""
    if kind == PYRAMID:
        return HEXAHEDRON, ids[:4] + [ids[4]] * 4
    if kind == WEDGE:
        return HEXAHEDRON, [ids[0], ids[1], ids[2], ids[2], ids[3], ids[4], ids[5], ids[5]]
    if kind == TETRA:
        return WEDGE, [ids[0], ids[1], ids[2], ids[3], ids[3], ids[3]]
    return kind, ids


def render(grid, camera):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetMaximumOpacity(1.0)  # the path length is the whole chord
    m.SetCountMissingRays(1)
    warnings = Warnings(m)
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    prop = meray.transfer_property([(lo, (1, 0.5, 0.2)), (hi, (0.2, 0.5, 1))],
                                   [(lo, 0.2), (hi, 1.0)], 0.5)
    image, length = meray.render_array(m, meray.make_volume(m, prop), camera, SIZE, SIZE,
                                       path_length=True)
    return m, image, length, warnings.messages


def judged(proper, camera, length, mapper, tmp_path):
    """The path lengths judged by the exact oracle on ``proper`` (1e-9 of the diagonal)."""
    exact, _ = oracle_scenes.exact_lengths(proper, camera, SIZE, SIZE, mapper.GetRayOffset(),
                                           str(tmp_path))
    return oracle_scenes.judge(exact, length, 1e-9 * oracle_scenes.diagonal(proper.GetBounds()))


@pytest.mark.parametrize("parallel", [False, True], ids=["perspective", "parallel"])
def test01_exporters_collapsed_cells_render_as_the_proper_mesh(tmp_path, parallel):
    """meray.data.mixed_box(3) (hexahedra, pyramids, wedges, tetrahedra sharing faces) with
    its pyramids and wedges written as hexahedra and its tetrahedra as wedges: the oracle on
    the proper mesh finds 0 wrong and 0 missing pixels, the image equals the proper mesh's
    (1e-5), and one warning counts the collapsed cells."""
    proper = meray.data.mixed_box(3, warp=0.0)
    collapsed = rewritten(proper, as_exporters_write)
    types = vtk_to_numpy(cell_types_array(proper))
    camera = meray.fit_camera(proper.GetBounds(), 27.0, 19.0, parallel=parallel)
    m, image, length, warnings = render(collapsed, camera)
    _, reference, _, _ = render(proper, camera)
    exact, unbalanced = oracle_scenes.exact_lengths(proper, camera, SIZE, SIZE, m.GetRayOffset(),
                                                    str(tmp_path))
    j = oracle_scenes.judge(exact, length, 1e-9 * oracle_scenes.diagonal(proper.GetBounds()))
    assert j.covered > 3000 and unbalanced == 0 and j.wrong == 0 and j.missing == 0, j.summary()
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
    assert np.abs(image - reference).max() <= 1e-5, float(np.abs(image - reference).max())
    n = int((types != HEXAHEDRON).sum())
    assert any(f"): {n} cells with repeated points are rendered as the cells" in w
               for w in warnings), warnings
    for kind in (TETRA, WEDGE, PYRAMID, HEXAHEDRON):
        assert m.GetNumberOfCellsOfType(kind) == int((types == kind).sum())


# One cell with repeated ids and its points, the cell it is and its proper ids: every collapse
# of one step, on points placed off every axis.
TET_POINTS = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0.2, 0.3, 1)]
PYRAMID_POINTS = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0.4, 0.6, 1)]
# Apex 0, then a trapezoid 1-2-4-3 (1-2 and 3-4 parallel: planar).
WEDGE_POINTS = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1.1, 0.2, 1), (0.2, 1.1, 1)]
SINGLE = [
    ("pyramid base edge -> tetra", TET_POINTS, PYRAMID, [0, 1, 1, 2, 3], TETRA, [0, 1, 2, 3]),
    ("wedge side edge -> pyramid", WEDGE_POINTS, WEDGE, [0, 1, 2, 0, 3, 4], PYRAMID,
     [1, 2, 4, 3, 0]),
    ("wedge two side edges -> tetra", TET_POINTS, WEDGE, [0, 1, 2, 0, 1, 3], TETRA, [0, 1, 2, 3]),
    ("hexahedron face -> pyramid", PYRAMID_POINTS, HEXAHEDRON, [0, 1, 2, 3, 4, 4, 4, 4], PYRAMID,
     [0, 1, 2, 3, 4]),
    ("hexahedron as tetra", TET_POINTS, HEXAHEDRON, [0, 1, 2, 2, 3, 3, 3, 3], TETRA,
     [0, 1, 2, 3]),
]


@pytest.mark.parametrize("case", SINGLE, ids=[c[0] for c in SINGLE])
def test02_one_collapse_is_the_cell_it_makes(tmp_path, case):
    """Its path lengths are the proper cell's, by the oracle (0 wrong, 0 missing), and it is
    counted as that cell."""
    from conftest import tet_grid

    _, pts, kind, ids, proper_kind, proper_ids = case
    values = [float(v) for v in range(len(pts))]
    collapsed = tet_grid(pts, [], values)
    collapsed.InsertNextCell(kind, len(ids), ids)
    proper = tet_grid(pts, [], values)
    proper.InsertNextCell(proper_kind, len(proper_ids), proper_ids)
    camera = meray.fit_camera(proper.GetBounds(), 33.0, 21.0)
    m, _, length, warnings = render(collapsed, camera)
    j = judged(proper, camera, length, m, tmp_path)
    assert j.covered > 1000 and j.wrong == 0 and j.missing == 0, j.summary()
    assert m.GetNumberOfCellsOfType(proper_kind) == 1
    assert any("): 1 cells with repeated points" in w for w in warnings), warnings


def test03_cells_without_volume_are_left_out():
    """Tetrahedra with a repeated point (as vtkDataSetTriangleFilter can leave them) and a
    hexahedron whose top is its bottom, added to rt_analytic(4) on its own points: refused
    the whole mesh before ("cell 320 repeats point 0"); now left out with a warning counting
    them, and the picture is the mesh's without them (tolerance 0)."""
    grid = meray.data.rt_analytic(4)
    camera = meray.fit_camera(grid.GetBounds(), 33.0, 21.0)
    _, reference, _, _ = render(grid, camera)
    damaged = vtkUnstructuredGrid()
    damaged.DeepCopy(grid)
    damaged.InsertNextCell(TETRA, 4, [0, 1, 2, 0])
    damaged.InsertNextCell(TETRA, 4, [5, 6, 6, 6])
    damaged.InsertNextCell(HEXAHEDRON, 8, [0, 1, 6, 5, 0, 1, 6, 5])
    m, image, _, warnings = render(damaged, camera)
    assert np.array_equal(image, reference), float(np.abs(image - reference).max())
    assert any("): 3 cells with repeated points have no volume" in w for w in warnings), warnings
    assert m.GetNumberOfCellsOfType(TETRA) == grid.GetNumberOfCells()


def test04_a_collapse_that_is_no_cell_is_an_error():
    """A hexahedron with three corners of its bottom in one point: a polyhedron that is none
    of the linear cells; an error naming the cell, as before."""
    grid = meray.data.rt_analytic(2)
    grid.InsertNextCell(HEXAHEDRON, 8, [0, 0, 0, 3, 9, 10, 12, 13])
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    with pytest.raises(meray.MERayError, match="cell 40 is a vtkHexahedron whose repeated points "
                                               "make none of the linear cells"):
        meray.render_array(m, meray.make_volume(m, meray.default_property((0.0, 300.0))),
                           meray.fit_camera(grid.GetBounds()), 16, 16)


def test05_collapsed_quadratic_hexahedron_is_its_wedge(tmp_path):
    """Found by review: a 20-node hexahedron with repeated nodes (an FEA code's 15-node wedge:
    corners 3 -> 2 and 7 -> 6, the mid-edge nodes of the collapsed edges onto those corners and
    edge 3-7's onto edge 2-6's) was refused ("bad mesh: cell 2 repeats point 2": a piece's
    index). Each piece is now the cell it collapses to, or nothing: the path lengths are the
    linear wedge's by the exact oracle (0 wrong, 0 missing)."""
    from conftest import tet_grid

    corners = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1],
                        [0, 1, 1]], dtype=float)
    edges = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6),
             (3, 7)]
    corners[3], corners[7] = corners[2], corners[6]
    points = [tuple(p) for p in corners] + [tuple((corners[a] + corners[b]) / 2) for a, b in edges]
    ids = list(range(20))
    ids[3], ids[7], ids[10], ids[14], ids[19] = 2, 6, 2, 6, 18
    values = [p[0] + 2 * p[1] for p in points]
    quadratic = tet_grid(points, [], values)
    quadratic.InsertNextCell(25, 20, ids)
    wedge = tet_grid(points, [], values)
    wedge.InsertNextCell(WEDGE, 6, [0, 1, 2, 4, 5, 6])
    camera = meray.fit_camera(wedge.GetBounds(), 33.0, 21.0)
    m, _, length, warnings = render(quadratic, camera)
    j = judged(wedge, camera, length, m, tmp_path)
    assert j.covered > 1000 and j.wrong == 0 and j.missing == 0, j.summary()
    assert any("quadratic cells with repeated nodes" in w for w in warnings), warnings
