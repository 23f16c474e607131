"""Cells in a space-filling order: the mapper reorders a mesh whose cells lie scattered in memory
(gmsh's Delaunay order) and keeps an ordered one; the picture is the input order's, bit for
bit, with cell and point scalars, tetrahedra and mixed cells, ME and EME, and judged by the
exact oracle; errors still name the input's cells; a time series keeps the reordered topology.
"""

import gzip
import os
import shutil

import numpy as np
import pytest
import vtk

import meray
import oracle_scenes
from cell_scenes import grid_of, use_scalars
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

SIZE = 64
AUTO, INPUT, SPACE_FILLING = 0, 1, 2


def gmsh_t5(tmp_path):
    """gmsh's tutorial t5 as gmsh 4.8.4 wrote it, with point scalars s = x + 2y + 3z and cell
    scalars c = the centroid's x - y."""
    out = tmp_path / "t5.msh"
    with gzip.open(os.path.join(meray.data.data_dir(), "external", "gmsh", "t5.msh.gz")) as f, \
            open(out, "wb") as g:
        shutil.copyfileobj(f, g)
    grid = meray.data.read_grid(str(out))
    p = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64)
    s = numpy_to_vtk(np.ascontiguousarray(p[:, 0] + 2 * p[:, 1] + 3 * p[:, 2]), deep=1)
    s.SetName("s")
    grid.GetPointData().SetScalars(s)
    cells = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
    centre = p[cells].mean(axis=1)
    c = numpy_to_vtk(np.ascontiguousarray(centre[:, 0] - centre[:, 1]), deep=1)
    c.SetName("c")
    grid.GetCellData().AddArray(c)
    return grid


def render(grid, order, mode="EME", cell_array=None, path_length=False, camera=None):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetCellOrder(order)
    m.SetMode({"EME": m.EME, "ME": m.ME}[mode])
    lo, hi = use_scalars(m, grid, cell_array)
    camera = camera or meray.fit_camera(grid.GetBounds(), azimuth=27, elevation=19)
    diag = oracle_scenes.diagonal(grid.GetBounds())
    volume = meray.make_volume(m, meray.default_property((lo, hi), unit_distance=0.2 * diag))
    out = meray.render_array(m, volume, camera, SIZE, SIZE, path_length=path_length)
    stats = meray.frame_statistics(m)
    assert stats["lost_rays"] == 0 and stats["missing_rays"] == 0, stats
    return m, out, stats, camera


def test01_gmsh_delaunay_mesh_is_reordered_with_the_same_picture(tmp_path):
    grid = gmsh_t5(tmp_path)
    m, (image, length), stats, camera = render(grid, AUTO, path_length=True)
    # gmsh's order: consecutive cells 6 typical edges apart at the median (a structured order
    # is under 1).
    assert stats["cells_reordered"] is True and stats["cell_spread"] > 4.0, stats
    assert m.GetCellsReordered() and m.GetCellOrderAsString() == "Auto"
    _, (kept, kept_length), kept_stats, _ = render(grid, INPUT, path_length=True)
    assert kept_stats["cells_reordered"] is False and kept_stats["cell_spread"] == 0.0
    # The copy: 4 ids and an input id a tetrahedron, 8 bytes each; nothing copied for the input's.
    copied = stats["bytes"]["copied_arrays"] - kept_stats["bytes"]["copied_arrays"]
    assert copied == 40 * grid.GetNumberOfCells(), stats["bytes"]
    assert kept_stats["bytes"]["copied_arrays"] == 0, kept_stats["bytes"]
    assert np.array_equal(image, kept), f"max |reordered - input order| {np.abs(image - kept).max():.3g}"
    assert np.array_equal(length, kept_length)
    assert image[..., 3].max() > 0.5  # a picture, not an empty one
    j, unbalanced = oracle_scenes.judge_lengths(grid, camera, length, m.GetRayOffset(),
                                                str(tmp_path))
    assert j.covered > 1000 and unbalanced == 0, j.summary()
    assert j.wrong == 0 and j.missing == 0 and j.spurious == 0, j.summary()


@pytest.mark.parametrize("mode", ["EME", "ME"])
def test02_cell_scalars_follow_their_cells(tmp_path, mode):
    grid = gmsh_t5(tmp_path)
    _, image, stats, _ = render(grid, AUTO, mode, cell_array="c")
    _, kept, _, _ = render(grid, INPUT, mode, cell_array="c")
    assert stats["cells_reordered"] is True
    assert np.array_equal(image, kept), f"max |reordered - input order| {np.abs(image - kept).max():.3g}"
    assert image[..., 3].max() > 0.5


@pytest.mark.parametrize("mode", ["EME", "ME"])
def test03_mixed_cells_in_space_filling_order(mode):
    # Hexahedra, wedges, pyramids and tetrahedra (offsets and shapes copied in the new order),
    # with two triangles the mapper leaves out (ids mapped twice).
    grid = meray.data.mixed_box(4, warp=0.3, seed=5)
    tri = vtk.vtkIdList()
    for p in (0, 1, 2):
        tri.InsertNextId(p)
    grid.InsertNextCell(vtk.VTK_TRIANGLE, tri)
    grid.InsertNextCell(vtk.VTK_TRIANGLE, tri)
    m, image, stats, _ = render(grid, SPACE_FILLING, mode)
    _, kept, kept_stats, _ = render(grid, INPUT, mode)
    assert stats["cells_reordered"] is True and kept_stats["cells_reordered"] is False
    assert np.array_equal(image, kept), f"max |reordered - input order| {np.abs(image - kept).max():.3g}"
    assert image[..., 3].max() > 0.1
    assert "CellOrder: SpaceFilling" in str(m)


def test04_an_ordered_mesh_is_kept_as_it_is():
    grid = meray.data.rt_analytic(12)
    m, _, stats, _ = render(grid, AUTO)
    # vtkDataSetTriangleFilter's order: hexahedron by hexahedron, half an edge at the median.
    assert stats["cells_reordered"] is False and 0.0 < stats["cell_spread"] < 1.0, stats
    assert stats["bytes"]["copied_arrays"] == 0, stats["bytes"]
    assert "CellOrder: Auto" in str(m)


def scattered_lattice(n=6, seed=2):
    """A lattice of tetrahedra whose cells are shuffled: (grid, order) with grid cell k the
    lattice's cell order[k]."""
    points, cells = [], []
    index = {}
    for k in range(n + 1):
        for j in range(n + 1):
            for i in range(n + 1):
                index[i, j, k] = len(points)
                points.append((i, j, k))
    for k in range(n):
        for j in range(n):
            for i in range(n):
                c = [index[i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1)] for b in range(8)]
                for t in ((0, 1, 3, 7), (0, 1, 5, 7), (0, 2, 3, 7), (0, 2, 6, 7), (0, 4, 5, 7),
                          (0, 4, 6, 7)):
                    cells.append((vtk.VTK_TETRA, [c[v] for v in t]))
    order = np.random.default_rng(seed).permutation(len(cells))
    return grid_of(points, [cells[o] for o in order]), order


def refused(grid):
    """The mapper's refusal of ``grid``: (mapper, its error message)."""
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    volume = meray.make_volume(m, meray.default_property((0, 30)))
    rgba = vtk.vtkFloatArray()
    rgba.SetNumberOfComponents(4)
    rgba.SetNumberOfTuples(16 * 16)
    assert not m.RenderToImage(volume, meray.fit_camera(grid.GetBounds()), 16, 16, rgba)
    return m, m.GetLastErrorMessage()


def test05_errors_name_the_input_cell():
    grid, _ = scattered_lattice()
    bad = 17  # an input cell: its point id outside the points
    connectivity = grid.GetCells().GetConnectivityArray()
    connectivity.SetValue(4 * bad + 2, grid.GetNumberOfPoints() + 3)
    connectivity.Modified()
    m, message = refused(grid)
    assert m.GetCellsReordered() is False  # no topology was built
    # The input's cell, not the number it had in the space-filling order.
    want = f"bad mesh: cell {bad} refers to point {grid.GetNumberOfPoints() + 3}, outside"
    assert message.startswith(want), message


def test06_changing_the_order_rebuilds_and_time_steps_keep_it():
    grid, _ = scattered_lattice()
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    volume = meray.make_volume(m, meray.default_property((0, 30), unit_distance=2.0))
    camera = meray.fit_camera(grid.GetBounds(), azimuth=20, elevation=10)
    first = meray.render_array(m, volume, camera, SIZE, SIZE)
    stats = meray.frame_statistics(m)
    assert stats["cells_reordered"] is True and stats["rebuilt_topology"] is True
    # The same cells in new arrays (a reader's next step): the reordered topology is kept.
    step = vtk.vtkUnstructuredGrid()
    step.DeepCopy(grid)
    m.SetInputData(step)
    again = meray.render_array(m, volume, camera, SIZE, SIZE)
    stats = meray.frame_statistics(m)
    assert stats["rebuilt_topology"] is False and stats["cells_reordered"] is True, stats
    assert np.array_equal(first, again)
    m.SetCellOrderToInput()
    kept = meray.render_array(m, volume, camera, SIZE, SIZE)
    stats = meray.frame_statistics(m)
    assert stats["rebuilt_topology"] is True and stats["cells_reordered"] is False, stats
    assert np.array_equal(first, kept)
    assert first[..., 3].max() > 0.5


def test07_command_line_says_which_order_ran(tmp_path):
    import cli_runs

    mesh = tmp_path / "t5.msh"
    with gzip.open(os.path.join(meray.data.data_dir(), "external", "gmsh", "t5.msh.gz")) as f, \
            open(mesh, "wb") as g:
        shutil.copyfileobj(f, g)
    outputs = {}
    for order in ("auto", "input", "space-filling"):
        png = tmp_path / f"{order}.png"
        r = cli_runs.run("render", str(mesh), "--width", "96", "--height", "96", "--cell-order",
                         order, "-o", str(png))
        assert r.returncode == 0, r.stderr
        line = next(line for line in r.stdout.splitlines() if line.startswith("cells:"))
        outputs[order] = (line, png.read_bytes())
    assert outputs["auto"][0].startswith("cells:    reordered along a space-filling curve")
    assert outputs["space-filling"][0] == outputs["auto"][0]
    assert outputs["input"][0] == "cells:    in the input's order"
    assert outputs["auto"][1] == outputs["input"][1] == outputs["space-filling"][1]
    bad = cli_runs.run("render", str(mesh), "--cell-order", "hilbert")
    cli_runs.assert_clean_failure(bad, 2, "--cell-order")


@pytest.mark.parametrize("count", [5, 3])
def test08_a_tetrahedron_of_another_point_count_is_refused_not_copied(count):
    # Regression: a scattered mesh of tetrahedra was copied four ids a cell; a VTK_TETRA of 5
    # ids wrote past the copy. It keeps its offsets now, and the topology's check names it.
    grid, _ = scattered_lattice()
    bad = 40
    cells = [(grid.GetCellType(c), [grid.GetCell(c).GetPointId(k) for k in range(4)])
             for c in range(grid.GetNumberOfCells())]
    cells[bad] = (vtk.VTK_TETRA, (cells[bad][1] + [cells[bad - 1][1][0]])[:count])
    points = [grid.GetPoint(p) for p in range(grid.GetNumberOfPoints())]
    grid = grid_of(points, cells)
    _, message = refused(grid)
    assert message.startswith(f"bad mesh: cell {bad} (a tetrahedron) has {count} points"), message


def test09_a_duplicated_cell_is_named_by_its_input_ids():
    # Regression: "cells A and B have the same vertices" named the two cells by their place in
    # the space-filling order.
    grid, _ = scattered_lattice()
    ids = vtk.vtkIdList()
    grid.GetCellPoints(57, ids)
    grid.InsertNextCell(vtk.VTK_TETRA, ids)
    copy = grid.GetNumberOfCells() - 1
    _, message = refused(grid)
    named = {f"cells 57 and {copy} ", f"cells {copy} and 57 "}
    assert any(message.startswith("bad mesh: " + n) for n in named), message
    assert "have the same vertices (a duplicated cell)" in message, message


def folding(grid, order):
    from cell_scenes import Warnings

    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetCellOrder(order)
    warnings = Warnings(m)
    volume = meray.make_volume(m, meray.default_property(grid.GetPointData().GetScalars().GetRange()))
    image = meray.render_array(m, volume, meray.fit_camera(grid.GetBounds(), 27.0, 19.0), 32, 32)
    assert m.GetLastErrorMessage() == "", m.GetLastErrorMessage()
    return [w for w in warnings.messages if "fold through themselves" in w], image, m


def test10_quadratic_cells_keep_their_pieces_together():
    # Regression: the pieces of each quadratic cell were ordered one by one, so the check of
    # their orientation against the cell's table compared the wrong pieces: valid cells were
    # called folded, folded ones not.
    from cell_scenes import elevate

    linear, _ = scattered_lattice(4)
    quadratic = elevate(linear, {vtk.VTK_TETRA: 24})  # VTK_QUADRATIC_TETRA
    warned, image, m = folding(quadratic, SPACE_FILLING)
    assert m.GetCellsReordered() and warned == [], warned
    kept_warned, kept, _ = folding(quadratic, INPUT)
    assert kept_warned == [] and np.array_equal(image, kept)
    # One quadratic tetrahedron alone, reordered: valid, it is not reported; with two mid-edge
    # nodes swapped (a misordered cell, as a reader may leave it), it is.
    corners = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    one = elevate(grid_of(corners, [(vtk.VTK_TETRA, [0, 1, 2, 3])]), {vtk.VTK_TETRA: 24})
    assert folding(one, SPACE_FILLING)[0] == []
    ids = vtk.vtkIdList()
    one.GetCellPoints(0, ids)
    a, b = ids.GetId(4), ids.GetId(5)  # the midpoints of edges 0-1 and 1-2
    ids.SetId(4, b)
    ids.SetId(5, a)
    one.GetCells().ReplaceCellAtId(0, ids)
    one.GetCells().Modified()
    warned, _, m = folding(one, SPACE_FILLING)
    assert m.GetCellsReordered()
    assert len(warned) == 1 and "): 1 quadratic cells or polyhedra fold" in warned[0], warned
