"""Polyhedral cells (VTK_POLYHEDRON, issue 24 item 3) rendered as tetrahedra of their own
vertices: each face split into the fan from its smallest point id (the rule of every other
cell's faces), cones from the first vertex the polyhedron is star-shaped from.

The same cells written as polyhedra and as VTK's own cell types must give the same path lengths
(and those are judged by the exact oracle); a polyhedron that has no such decomposition is
refused with the reason, never rendered wrongly.
"""

import numpy as np
import pytest

import meray
import oracle_scenes
from conftest import meray_cli
from cell_scenes import face_stream, grid_of, render  # noqa: F401
from vtkmodules.vtkCommonCore import vtkIdList
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

SIZE = 160
TETRA, HEXAHEDRON, WEDGE, POLYHEDRON = 10, 12, 13, 42


def as_polyhedra(grid):
    """``grid`` with every cell written as a VTK_POLYHEDRON of its faces."""
    out = vtkUnstructuredGrid()
    out.SetPoints(grid.GetPoints())
    out.GetPointData().ShallowCopy(grid.GetPointData())
    for c in range(grid.GetNumberOfCells()):
        cell = grid.GetCell(c)
        faces = [[cell.GetFace(f).GetPointId(k) for k in range(cell.GetFace(f).GetNumberOfPoints())]
                 for f in range(cell.GetNumberOfFaces())]
        out.InsertNextCell(POLYHEDRON, face_stream(faces))
    return out


def extruded(polygon, height=1.0, shift=(0.2, 0.1)):
    """Points of a polygon (counter-clockwise) at z = 0 and, shifted, at z = height, and the
    faces of the prism over it."""
    n = len(polygon)
    points = [(x, y, 0.0) for x, y in polygon] + \
        [(x + shift[0], y + shift[1], height) for x, y in polygon]
    faces = [list(range(n))[::-1], list(range(n, 2 * n))] + \
        [[k, (k + 1) % n, n + (k + 1) % n, n + k] for k in range(n)]
    return points, faces


@pytest.mark.parametrize("mode", ["ME", "EME"])
def test01_prisms_written_as_polyhedra(tmp_path, mode):
    """The warped honeycomb of prisms and wedges written as polyhedra: path lengths equal the
    prisms' (which the oracle judges exact: 0 wrong, 0 missing), the image of a linear field
    too (1e-5), and the counts say what was rendered."""
    prisms = meray.data.honeycomb(3, 2, warp=0.1)
    prisms.GetPointData().SetActiveScalars("linear")
    polyhedra = as_polyhedra(prisms)
    camera = meray.fit_camera(prisms.GetBounds(), 27.0, 19.0)
    m, image, length = render(polyhedra, camera, mode, scalars="linear")
    _, reference, reference_length = render(prisms, camera, mode, scalars="linear")
    exact, unbalanced = oracle_scenes.exact_lengths(prisms, camera, SIZE, SIZE, m.GetRayOffset(),
                                                    str(tmp_path))
    tolerance = 1e-9 * oracle_scenes.diagonal(prisms.GetBounds())
    j = oracle_scenes.judge(exact, length, tolerance)
    assert j.covered > 5000 and unbalanced == 0 and j.wrong == 0 and j.missing == 0, j.summary()
    assert np.abs(length - reference_length).max() <= tolerance
    assert np.abs(image - reference).max() <= 1e-5
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
    assert m.GetNumberOfSubdividedCellsOfType(POLYHEDRON) == 24
    assert m.GetNumberOfCellsOfType(TETRA) > 24


def test02_a_concave_polyhedron_star_shaped_from_a_vertex(tmp_path):
    """An extruded L (concave, star-shaped from its inner corner's vertices) as one polyhedron:
    its path lengths are those of the same L as three hexahedra, judged by the oracle."""
    l_shape = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    points, faces = extruded(l_shape)
    # The same solid as hexahedra over the squares [0,1]^2, [1,2]x[0,1], [0,1]x[1,2].
    extra = [(1, 0), (1, 1), (0, 1)]
    hex_points = points + [(x, y, 0.0) for x, y in extra] + [(x + 0.2, y + 0.1, 1.0)
                                                             for x, y in extra]
    a, b, c = 12, 13, 14  # (1, 0), (1, 1), (0, 1) below; +3 above
    quads = [[0, a, b, c], [a, 1, 2, b], [c, b, 4, 5]]
    top = {0: 6, 1: 7, 2: 8, 4: 10, 5: 11, a: a + 3, b: b + 3, c: c + 3}
    hexahedra = grid_of(hex_points, [(HEXAHEDRON, q + [top[k] for k in q]) for q in quads])
    polyhedron = grid_of(points, [(POLYHEDRON, faces)])
    camera = meray.fit_camera(hexahedra.GetBounds(), 27.0, 19.0)
    m, _, length = render(polyhedron, camera)
    j, unbalanced = oracle_scenes.judge_lengths(hexahedra, camera, length, m.GetRayOffset(),
                                                str(tmp_path))
    assert j.covered > 3000 and unbalanced == 0 and j.wrong == 0 and j.missing == 0, j.summary()


@pytest.mark.parametrize("case", ["U", "twisted", "open"])
def test03_polyhedra_without_a_decomposition_are_refused(case):
    """An extruded U (star-shaped from none of its vertices), a wedge whose side quad crosses
    itself, one with a face missing: a one-line error that says why, no picture."""
    if case == "U":
        u_shape = [(0, 0), (3, 0), (3, 2), (2, 2), (2, 1), (1, 1), (1, 2), (0, 2)]
        points, faces = extruded(u_shape)
        grid, why = grid_of(points, [(POLYHEDRON, faces)]), "star-shaped from none of its vertices"
    elif case == "twisted":
        # A quad side given backwards: the faces cannot all be turned alike.
        points, faces = extruded([(0, 0), (1, 0), (0, 1)])
        faces[2] = [faces[2][0], faces[2][3], faces[2][1], faces[2][2]]
        grid, why = grid_of(points, [(POLYHEDRON, faces)]), "in 1 face"
    else:
        points, faces = extruded([(0, 0), (1, 0), (0, 1)])
        grid, why = grid_of(points, [(POLYHEDRON, faces[:-1])]), "is in 1 face"
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    prop = meray.transfer_property([(0, (1, 1, 1)), (10, (1, 1, 1))], [(0, 0.1), (10, 1)])
    camera = meray.fit_camera(grid.GetBounds(), 27.0, 19.0)
    with pytest.raises(meray.MERayError) as error:
        meray.render_array(m, meray.make_volume(m, prop), camera, 32, 32)
    message = str(error.value)
    assert "cell 0 is a polyhedron meray cannot split into tetrahedra" in message, message
    assert why in message, message


def test04_command_line_renders_polyhedra(tmp_path):
    """`meray render` of a .vtu of polyhedra says what it did with them and loses no ray."""
    path = tmp_path / "polyhedra.vtu"
    w = vtkXMLUnstructuredGridWriter()
    w.SetFileName(str(path))
    w.SetInputData(as_polyhedra(meray.data.honeycomb(2, 1)))
    assert w.Write() == 1
    out = tmp_path / "polyhedra.png"
    result = meray_cli("render", path, "--size", "64x64", "-o", out)
    assert result.returncode == 0, result.stderr
    assert "6 polyhedra rendered as tetrahedra (cones over their faces" in result.stdout, \
        result.stdout
    assert "lost rays: 0, missing rays: 0" in result.stdout, result.stdout


def star():
    """An extruded five-pointed star spikier than the pentagram (inner radius 1/4): star-shaped
    only from around its centre, from none of its 20 vertices; and the same solid as 8 wedges
    (the 5 spikes and 3 of the inner pentagon)."""
    outline = []
    for k in range(5):
        for radius, angle in ((1.0, 2 * np.pi * k / 5), (0.25, 2 * np.pi * (k + 0.5) / 5)):
            outline.append((radius * np.cos(angle), radius * np.sin(angle)))
    points, faces = extruded(outline, shift=(0.0, 0.0))
    n = len(outline)
    triangles = [(2 * k, 2 * k + 1, (2 * k - 1) % n) for k in range(5)] + \
        [(1, 3, 5), (1, 5, 7), (1, 7, 9)]
    wedges = [(WEDGE, [a, b, c, a + n, b + n, c + n]) for a, b, c in triangles]
    return grid_of(points, [(POLYHEDRON, faces)]), grid_of(points, wedges)


@pytest.mark.parametrize("mode", ["ME", "EME"])
def test05_a_polyhedron_star_shaped_only_from_its_centre(tmp_path, mode):
    """The star is coned from its centre (a new point, its value the mean of the vertices'):
    path lengths exact by the oracle on its 8 wedges, and for a linear field, which the mean
    reproduces at the centre, the wedges' image (1e-5). Its caps are not convex: split by
    clipped ears, 8 triangles each."""
    polyhedron, wedges = star()
    camera = meray.fit_camera(wedges.GetBounds(), 27.0, 19.0)
    m, image, length = render(polyhedron, camera, mode)
    _, reference, _ = render(wedges, camera, mode)
    j, unbalanced = oracle_scenes.judge_lengths(wedges, camera, length, m.GetRayOffset(),
                                                str(tmp_path))
    assert j.covered > 3000 and unbalanced == 0 and j.wrong == 0 and j.missing == 0, j.summary()
    assert np.abs(image - reference).max() <= 1e-5
    assert m.GetNumberOfCellsOfType(TETRA) == 36  # 2 x 8 cap triangles + 10 x 2 side ones


def test06_moving_points_moves_the_centre():
    """Points of the star moved in place (NumPy, with Modified()): the next frame equals a
    fresh mapper's (the centre is recomputed from the moved vertices)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    polyhedron, _ = star()
    camera = meray.fit_camera(polyhedron.GetBounds(), 27.0, 19.0)
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(polyhedron)
    prop = meray.transfer_property([(0, (1, 0.5, 0.2)), (10, (0.2, 0.5, 1))], [(0, 0.2), (10, 1)])
    volume = meray.make_volume(m, prop)
    meray.render_array(m, volume, camera, 64, 64)
    xyz = vtk_to_numpy(polyhedron.GetPoints().GetData())
    xyz[:, 2] *= 1.5
    polyhedron.GetPoints().GetData().Modified()
    moved, _ = meray.render_array(m, volume, camera, 64, 64, path_length=True)
    fresh = meray.vtkMERayVolumeMapper()
    fresh.SetInputData(polyhedron)
    expected, _ = meray.render_array(fresh, meray.make_volume(fresh, prop), camera, 64, 64,
                                     path_length=True)
    assert np.array_equal(moved, expected)


def test07_merged_blocks_keep_their_faces(tmp_path):
    """Polyhedra in two blocks of a multi-block set, merged by vtkMERayMergeBlocks (the path of
    every .vtm, .pvtu and multi-zone file): the face streams are renumbered with the points, so
    the merged grid renders as the unsplit one (path lengths equal to 1e-9 of the diagonal)."""
    from conftest import with_cells
    from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet

    whole = as_polyhedra(meray.data.honeycomb(2, 2))
    blocks = vtkMultiBlockDataSet()
    half = whole.GetNumberOfCells() // 2
    for b, cells in enumerate((range(0, half), range(half, whole.GetNumberOfCells()))):
        streams = []
        for c in cells:
            stream = vtkIdList()
            whole.GetFaceStream(c, stream)
            streams.append((POLYHEDRON, [stream.GetId(k) for k in range(stream.GetNumberOfIds())]))
        blocks.SetBlock(b, with_cells(whole, streams))  # each block with every point
    merge = meray.vtkMERayMergeBlocks()
    merge.SetInputData(blocks)
    merge.Update()
    merged = merge.GetOutput()
    assert merged.GetNumberOfCells() == whole.GetNumberOfCells()
    camera = meray.fit_camera(whole.GetBounds(), 27.0, 19.0)
    _, _, length = render(merged, camera)
    _, _, reference = render(whole, camera)
    tolerance = 1e-9 * oracle_scenes.diagonal(whole.GetBounds())
    assert (reference > 0).sum() > 3000 and np.abs(length - reference).max() <= tolerance


def test08_moving_points_redo_the_split():
    """The L polyhedron, coned from its vertex 0 at (0, 0), with that vertex moved to
    (1.5, 0) in place (Modified()): the L is no longer star-shaped from it, its old cones would
    overlap. The split is redone (from another vertex), and the picture equals a fresh
    mapper's."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    points, faces = extruded([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
    grid = grid_of(points, [(POLYHEDRON, faces)])
    camera = meray.fit_camera((0, 2.3, 0, 2.2, 0, 1), 27.0, 19.0)
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    prop = meray.transfer_property([(0, (1, 0.5, 0.2)), (10, (0.2, 0.5, 1))], [(0, 0.2), (10, 1)])
    volume = meray.make_volume(m, prop)
    meray.render_array(m, volume, camera, 64, 64)
    first = m.GetNumberOfCellsOfType(TETRA)
    xyz = vtk_to_numpy(grid.GetPoints().GetData())
    xyz[0, :2] = (1.5, 0.0)  # vertex 0, bottom
    xyz[6, :2] = (1.7, 0.1)  # ... and top (the top is shifted by (0.2, 0.1))
    grid.GetPoints().GetData().Modified()
    moved = meray.render_array(m, volume, camera, 64, 64, path_length=True)
    fresh = meray.vtkMERayVolumeMapper()
    fresh.SetInputData(grid)
    expected = meray.render_array(fresh, meray.make_volume(fresh, prop), camera, 64, 64,
                                  path_length=True)
    assert np.array_equal(moved[1], expected[1]) and np.array_equal(moved[0], expected[0])
    assert m.GetNumberOfCellsOfType(TETRA) == fresh.GetNumberOfCellsOfType(TETRA) != first
