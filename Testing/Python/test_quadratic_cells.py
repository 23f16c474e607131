"""Quadratic cells rendered as linear cells of their own nodes (issue 24 item 2).

FEA meshes are mostly quadratic: 10-node tetrahedra, 20-node hexahedra, 15-node wedges. The
mapper cuts each into linear cells of its nodes (Filters/Core/QuadraticCells.h) without a flag.
A quadratic cell whose edges are straight (its mid-edge nodes at the middle) is exactly the
linear cell of its corners, so the exact oracle judges its path lengths against that linear
mesh: a piece missing or overlapping shows as wrong or missing pixels. (Two neighbours that cut
a shared face differently, as 20-node hexahedra do through their first mid-edge node, do not:
the renderer walks such an interface as two touching boundaries, exactly.) Quadratic meshes are made here from linear ones by adding the
mid-edge (face, centre) nodes once per edge (face, cell), shared as an FEA mesher shares them.
"""

import os

import numpy as np
import pytest

import meray
from meray.vtkcompat import cell_types_array
import oracle_scenes
from cell_scenes import _cell_points, elevate, use_scalars  # noqa: F401
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

SIZE = 160

NAMES = {24: "tetra10", 25: "hexahedron20", 29: "hexahedron27", 26: "wedge15", 31: "wedge12",
         32: "wedge18", 27: "pyramid13"}
PIECES = {24: 8, 25: 18, 29: 8, 26: 13, 31: 4, 32: 8, 27: 11}


def hexahedra(n=3, seed=11):
    """n^3 hexahedra of a lattice under one random (seeded) affine map: no face along an axis
    of the view, every face planar (a parallelepiped lattice)."""
    rng = np.random.default_rng(seed)
    a = np.eye(3) + 0.25 * rng.standard_normal((3, 3))
    ijk = np.stack(np.meshgrid(*[np.arange(n + 1)] * 3, indexing="ij"), -1).reshape(-1, 3)
    index = lambda i, j, k: (i * (n + 1) + j) * (n + 1) + k
    grid = vtkUnstructuredGrid()
    vp = vtkPoints()
    vp.SetDataTypeToDouble()
    vp.SetData(numpy_to_vtk((ijk / n) @ a.T, deep=True))
    grid.SetPoints(vp)
    for i in range(n):
        for j in range(n):
            for k in range(n):
                grid.InsertNextCell(12, 8, [index(i, j, k), index(i + 1, j, k),
                                            index(i + 1, j + 1, k), index(i, j + 1, k),
                                            index(i, j, k + 1), index(i + 1, j, k + 1),
                                            index(i + 1, j + 1, k + 1), index(i, j + 1, k + 1)])
    s = numpy_to_vtk(ijk[:, 0] + 2.0 * ijk[:, 1] - ijk[:, 2] + 0.0, deep=True)
    s.SetName("s")
    grid.GetPointData().SetScalars(s)
    return grid


def wedges(n=3, seed=12):
    """hexahedra(n) with each hexahedron split into two wedges along a diagonal plane."""
    hexes = hexahedra(n, seed)
    grid = vtkUnstructuredGrid()
    grid.SetPoints(hexes.GetPoints())
    grid.GetPointData().SetScalars(hexes.GetPointData().GetScalars())
    for c in range(hexes.GetNumberOfCells()):
        p = _cell_points(hexes, c)
        grid.InsertNextCell(13, 6, [p[0], p[1], p[2], p[4], p[5], p[6]])
        grid.InsertNextCell(13, 6, [p[0], p[2], p[3], p[4], p[6], p[7]])
    return grid


def mixed():
    """meray.data.mixed_box(3) with planar faces: hexahedra, pyramids, wedges and tetrahedra
    sharing faces, each made its quadratic cell of mid-edge nodes."""
    return meray.data.mixed_box(3, warp=0.0)


MESHES = {
    "tetra10": (lambda: meray.data.rt_analytic(4), {10: 24}),
    "hexahedron20": (hexahedra, {12: 25}),
    "hexahedron27": (hexahedra, {12: 29}),
    "wedge15": (wedges, {13: 26}),
    "wedge12": (wedges, {13: 31}),
    "wedge18": (wedges, {13: 32}),
    "mixed-serendipity": (mixed, {10: 24, 12: 25, 13: 26, 14: 27}),
}


def render(grid, camera, path_length=True, cell_array=None):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetCountMissingRays(1)
    # No early termination: a ray stops at the end of the cell where it saturates, and the
    # pieces end elsewhere than the linear cells; the path length is then the whole chord.
    m.SetMaximumOpacity(1.0)
    lo, hi = use_scalars(m, grid, cell_array)
    prop = meray.transfer_property([(lo, (1, 0.5, 0.2)), (hi, (0.2, 0.5, 1))],
                                   [(lo, 0.2), (hi, 1.0)], 0.5)
    result = meray.render_array(m, meray.make_volume(m, prop), camera, SIZE, SIZE,
                                path_length=path_length)
    return m, result


@pytest.mark.parametrize("parallel", [False, True], ids=["perspective", "parallel"])
@pytest.mark.parametrize("name", list(MESHES))
def test01_straight_quadratic_mesh_is_its_linear_mesh(tmp_path, name, parallel):
    """Path lengths through the quadratic mesh, judged by the exact oracle on the linear mesh
    of its corners: 0 wrong, 0 missing, 0 spurious (1e-9 of the diagonal), no lost or missing
    ray; each quadratic cell counted, and its pieces counted as the linear cells they are."""
    make, choose = MESHES[name]
    linear = make()
    grid = elevate(linear, choose)
    camera = meray.fit_camera(grid.GetBounds(), 27.0, 19.0, parallel=parallel)
    m, (image, length) = render(grid, camera)
    exact, unbalanced = oracle_scenes.exact_lengths(linear, camera, SIZE, SIZE,
                                                    m.GetRayOffset(), str(tmp_path))
    j = oracle_scenes.judge(exact, length, 1e-9 * oracle_scenes.diagonal(grid.GetBounds()))
    assert j.covered > 3000, j.summary()
    assert unbalanced == 0 and j.wrong == 0 and j.missing == 0 and j.spurious == 0, j.summary()
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
    types = vtk_to_numpy(cell_types_array(linear))
    pieces = 0
    for lin, quad in choose.items():
        n = int((types == lin).sum())
        assert m.GetNumberOfSubdividedCellsOfType(quad) == n
        assert meray.vtkMERayVolumeMapper.GetNumberOfLinearPieces(quad) == PIECES[quad]
        pieces += n * PIECES[quad]
    rendered = sum(m.GetNumberOfCellsOfType(t) for t in range(10, 15))
    assert rendered == pieces + int((~np.isin(types, list(choose))).sum())


def test02_tetra10_with_a_linear_field_renders_as_the_linear_mesh():
    """Point scalars at the mid-edge nodes the mean of the corners' (a linear field): the
    picture equals the 4-node mesh's to float rounding (2e-6 measured; tolerance 1e-5)."""
    linear = meray.data.rt_analytic(6)
    camera = meray.fit_camera(linear.GetBounds(), 31.0, 17.0)
    _, (a, _) = render(linear, camera)
    _, (b, _) = render(elevate(linear, {10: 24}), camera)
    assert (a[..., 3] > 0.01).sum() > 5000
    assert np.abs(a - b).max() <= 1e-5, float(np.abs(a - b).max())


def test03_cell_scalars_of_quadratic_cells():
    """A cell array on 20-node hexahedra: every piece takes its cell's value, so the picture
    equals the 8-node mesh's with the same cell array (tolerance 1e-5)."""
    linear = hexahedra(3)
    values = numpy_to_vtk(np.arange(linear.GetNumberOfCells(), dtype=np.float64) % 5, deep=True)
    values.SetName("region")
    linear.GetCellData().AddArray(values)
    quadratic = elevate(linear, {12: 25})
    camera = meray.fit_camera(linear.GetBounds(), 31.0, 17.0)
    _, (a, _) = render(linear, camera, cell_array="region")
    _, (b, _) = render(quadratic, camera, cell_array="region")
    assert (a[..., 3] > 0.01).sum() > 5000
    assert np.abs(a - b).max() <= 1e-5, float(np.abs(a - b).max())


def test04_quadratic_cell_with_the_wrong_number_of_points_is_an_error():
    grid = elevate(meray.data.rt_analytic(2), {10: 24})
    grid.InsertNextCell(24, 4, [0, 1, 2, 3])
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    with pytest.raises(meray.MERayError, match=r"cell 40 \(a vtkQuadraticTetra\) has 4 points "
                                               r"instead of 10"):
        meray.render_array(m, meray.make_volume(m, meray.default_property((0.0, 1.0))),
                           meray.fit_camera(grid.GetBounds()), 16, 16)


def test05_cli_renders_quadratic_tetrahedra_without_a_flag(tmp_path):
    """`meray render` on a .vtu of 10-node tetrahedra: rendered (no --tetrahedralize), with a
    note line saying what they were cut into."""
    from conftest import meray_cli
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    path = tmp_path / "tetra10.vtu"
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(elevate(meray.data.rt_analytic(4), {10: 24}))
    assert writer.Write() == 1
    result = meray_cli("render", path, "--size", "64x64", "-o", tmp_path / "out.png")
    assert result.returncode == 0, result.stderr
    assert ("note:     quadratic cells rendered as 2,560 linear cells of their own nodes "
            "(320 QuadraticTetra cells into 8 each)") in result.stdout, result.stdout
    assert os.path.getsize(tmp_path / "out.png") > 100
