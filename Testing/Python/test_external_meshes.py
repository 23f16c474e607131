"""Meshes written by other people's tools (issue 24 item 7): OpenFOAM (a tutorial case, its
polyhedral dual, its EnSight export), CalculiX (20-node hexahedra, wedges) and gmsh (tetrahedra
and wedges), from the examples those tools ship (Data/external/README.md). Each is read as a
user reads it and rendered through RenderToImage; the exact oracle judges the path lengths.
"""

import os
import re

import numpy as np
import pytest

import meray
import oracle_scenes
from conftest import cell_points, meray_cli, with_cells
from cell_scenes import render
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

SIZE = 160
HEXAHEDRON, POLYHEDRON = 12, 42


def external(*parts):
    return os.path.join(meray.data.data_dir(), "external", *parts)


def unpacked(tmp_path, *parts):
    """A gzipped file of Data/external as the tool wrote it, in tmp_path (meshio reads files
    as they are; they are stored compressed)."""
    import gzip
    import shutil

    out = tmp_path / parts[-1][:-3]
    with gzip.open(external(*parts)) as f, open(out, "wb") as g:
        shutil.copyfileobj(f, g)
    return str(out)


def with_z(grid):
    """``grid`` with point scalars ``s`` = z (meshes without results have no array)."""
    z = vtk_to_numpy(grid.GetPoints().GetData())[:, 2].astype(np.float64)
    array = numpy_to_vtk(np.ascontiguousarray(z), deep=1)
    array.SetName("s")
    grid.GetPointData().AddArray(array)
    return grid


def volume_cells(grid):
    """The 3D cells of ``grid`` (readers keep surface and line elements beside them)."""
    return with_cells(grid, [(grid.GetCellType(c), cell_points(grid, c))
                             for c in range(grid.GetNumberOfCells())
                             if grid.GetCell(c).GetCellDimension() == 3])


def judged(grid, oracle_grid, tmp_path, scalars="s", tolerance=1e-9):
    camera = meray.fit_camera(grid.GetBounds(), 27.0, 19.0)
    m, image, length = render(grid, camera, scalars=scalars)
    exact, unbalanced = oracle_scenes.exact_lengths(oracle_grid, camera, SIZE, SIZE,
                                                    m.GetRayOffset(), str(tmp_path))
    j = oracle_scenes.judge(exact, length, tolerance)
    assert unbalanced == 0 and j.missing == 0, j.summary()
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
    return m, length, j


def is_the_case(grid, pressure, tmp_path):
    """``grid`` (another tool's file of the TJunction flow) is the OpenFOAM case: its points and
    cells, its cell array ``pressure`` the case's p (1e-6: ASCII files round), and path lengths
    the oracle computes on the case (1e-9 of the diagonal)."""
    case = meray.data.read_grid(external("openfoam-tjunction"))
    assert grid.GetNumberOfCells() == 3875 and grid.GetNumberOfPoints() == 5616
    theirs = np.sort(vtk_to_numpy(grid.GetCellData().GetArray(pressure)))
    case_p = np.sort(vtk_to_numpy(case.GetCellData().GetArray("p")))
    assert np.abs(theirs - case_p).max() <= 1e-6 * np.abs(case_p).max()
    tolerance = 1e-9 * oracle_scenes.diagonal(case.GetBounds())
    _, _, j = judged(with_z(grid), with_z(case), tmp_path, tolerance=tolerance)
    assert j.covered > 1500 and j.wrong == 0, j.summary()


def test01_openfoam_case_with_its_flow(tmp_path):
    """The TJunction tutorial case (blockMesh, pimpleFoam): 3,875 hexahedra and the flow's
    pressure as point data; exact by the oracle (1e-9 of the diagonal)."""
    grid = meray.data.read_grid(external("openfoam-tjunction"))
    assert grid.GetNumberOfCells() == 3875 and grid.GetPointData().GetArray("p") is not None
    lo, hi = grid.GetPointData().GetArray("p").GetRange()
    assert hi > lo  # the flow has developed
    tolerance = 1e-9 * oracle_scenes.diagonal(grid.GetBounds())
    _, _, j = judged(grid, grid, tmp_path, scalars="p", tolerance=tolerance)
    assert j.covered > 1500 and j.wrong == 0, j.summary()


def test02_openfoams_polyhedral_dual_is_the_same_domain(tmp_path):
    """polyDualMesh's 1,936 polyhedra (some non-convex: L-shaped cells at the T's corners,
    coned from their centre) and 3,680 hexahedra fill the TJunction's domain: the path lengths
    equal those the oracle computes on the primal hexahedra. (VTK's own decomposition of these
    polyhedra, vtkOpenFOAMReader's DecomposePolyhedra, misses cells there: 8 of 2,683 pixels
    off by up to 0.02 at 200^2 when this test was written.)"""
    dual = with_z(meray.data.read_grid(external("openfoam-tjunction-dual")))
    primal = with_z(meray.data.read_grid(external("openfoam-tjunction")))
    tolerance = 1e-9 * oracle_scenes.diagonal(primal.GetBounds())
    m, _, j = judged(dual, primal, tmp_path, tolerance=tolerance)
    assert j.covered > 1500 and j.wrong == 0, j.summary()
    assert m.GetNumberOfSubdividedCellsOfType(POLYHEDRON) == 1936
    assert m.GetNumberOfCellsOfType(HEXAHEDRON) == 3680


def test03_ensight_export_is_the_openfoam_case(tmp_path):
    """foamToEnsight's EnSight Gold case of the same flow: its boundary patches left out, the
    internal mesh's path lengths those of the OpenFOAM case (judged by the oracle), and its
    cell pressure the case's."""
    is_the_case(meray.data.read_grid(external("ensight-tjunction", "TJunction.case")), "p",
                tmp_path)


def test04_calculix_quadratic_hexahedra(tmp_path):
    """CalculiX's 560 C3D20R hexahedra, rendered without a flag as linear pieces of their
    nodes: against the oracle on their corner hexahedra, only rays through the curved faces
    differ (the mid-edge nodes sit up to 0.0096 off the chords): no pixel missing, 97 % exact,
    none off by more than 0.1 (paths up to 7.6 long)."""
    grid = with_z(meray.data.read_grid(unpacked(tmp_path, "calculix", "solverfile.inp.gz")))
    corners = with_cells(grid, [(HEXAHEDRON, cell_points(grid, c)[:8])
                                for c in range(grid.GetNumberOfCells())])
    m, length, j = judged(grid, corners, tmp_path)
    assert j.covered > 3000 and j.wrong <= 0.03 * j.covered, j.summary()
    _, _, loose = judged(grid, corners, tmp_path, tolerance=0.1)
    assert loose.wrong == 0, loose.summary()
    assert m.GetNumberOfSubdividedCellsOfType(25) == 560  # VTK_QUADRATIC_HEXAHEDRON


@pytest.mark.parametrize("name,path", [("calculix wedges", ("calculix", "c3d6.inp")),
                                       ("gmsh tetrahedra and wedges", ("gmsh", "t3.msh.gz"))])
def test05_linear_meshes_are_exact(tmp_path, name, path):
    """CalculiX's C3D6 wedges and gmsh's extrusion tutorial (tetrahedra and wedges, with its
    surface and line elements left out by the mapper): exact by the oracle."""
    file = unpacked(tmp_path, *path) if path[-1].endswith(".gz") else external(*path)
    grid = with_z(meray.data.read_grid(file))
    volume = volume_cells(grid)
    tolerance = 1e-9 * oracle_scenes.diagonal(volume.GetBounds())
    _, _, j = judged(grid, volume, tmp_path, tolerance=tolerance)
    assert j.covered > 1000 and j.wrong == 0, j.summary()


def corner_cells(grid):
    """The linear cells of the corners of ``grid``'s quadratic tetrahedra and wedges."""
    linear = {24: (10, 4), 32: (13, 6), 26: (13, 6)}  # tetra10, wedge18, wedge15
    return with_cells(grid, [(linear[grid.GetCellType(c)][0],
                              cell_points(grid, c)[:linear[grid.GetCellType(c)][1]])
                             for c in range(grid.GetNumberOfCells())
                             if grid.GetCellType(c) in linear])


def test06_gmsh_second_order_mesh(tmp_path):
    """gmsh -order 2 on its extrusion tutorial: 10-node tetrahedra and 18-node wedges, whose
    mid-edge nodes gmsh puts on the curved geometry. meshio 5.0 passes the 18-node wedges'
    nodes in gmsh's order (which tangled every one: 3 lost rays at 96^2, 10 at 200^2, before
    meray.formats reordered them); now no ray is lost or missing, and the oracle on the corner
    cells (straight edges) agrees with every path to 10 % of the longest: the curved faces
    bulge by less. Pixels on the silhouette may be covered by one and not the other (0.5 %)."""
    grid = with_z(meray.data.read_grid(unpacked(tmp_path, "gmsh", "t3-order2.msh.gz")))
    assert grid.GetNumberOfCells() > 4000
    corners = corner_cells(grid)
    camera = meray.fit_camera(grid.GetBounds(), 27.0, 19.0)
    m, _, length = render(grid, camera)
    exact, unbalanced = oracle_scenes.exact_lengths(corners, camera, SIZE, SIZE,
                                                    m.GetRayOffset(), str(tmp_path))
    j = oracle_scenes.judge(exact, length, 0.1 * float(length.max()))
    assert unbalanced == 0 and j.covered > 5000 and j.wrong == 0, j.summary()
    assert j.missing + j.spurious <= 0.005 * j.covered, j.summary()
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
    assert not folding_warnings(grid)


def folding_warnings(grid):
    """The mapper's warnings about cells that fold, for ``grid`` (scalars ``s``)."""
    from cell_scenes import Warnings

    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    grid.GetPointData().SetActiveScalars("s")
    warnings = Warnings(m)
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    prop = meray.transfer_property([(lo, (1, 1, 1)), (hi, (1, 1, 1))], [(lo, 0.1), (hi, 1.0)])
    meray.render_array(m, meray.make_volume(m, prop),
                       meray.fit_camera(grid.GetBounds(), 27.0, 19.0), 32, 32)
    return [w for w in warnings.messages if "fold through themselves" in w]


def test07_misordered_quadratic_cells_are_warned_about(tmp_path):
    """The same wedges with their nodes put back in gmsh's order (as meshio 5.0 delivers them):
    the mapper warns that they fold through themselves, counting them."""
    grid = with_z(meray.data.read_grid(unpacked(tmp_path, "gmsh", "t3-order2.msh.gz")))
    gmsh_order = [0, 1, 2, 3, 4, 5, 6, 8, 12, 7, 13, 14, 9, 11, 10, 15, 17, 16]
    cells = []
    for c in range(grid.GetNumberOfCells()):
        p = cell_points(grid, c)
        cells.append((grid.GetCellType(c), [p[k] for k in gmsh_order]
                      if grid.GetCellType(c) == 32 else p))
    shuffled = with_cells(grid, cells)
    wedges = sum(1 for kind, _ in cells if kind == 32)
    folded = folding_warnings(shuffled)
    assert len(folded) == 1, folded
    count = int(re.search(r"(\d+) quadratic cells or polyhedra fold", folded[0]).group(1))
    assert wedges == 1564 and 0.5 * wedges < count <= wedges, folded


def test08_command_line_on_the_openfoam_case(tmp_path):
    """`meray render` of the case folder: the flow's pressure by default, no ray lost, and the
    VTK arrays' size as they are (608 KiB: VTK 9.1's GetActualMemorySize() said 287 MiB,
    counting the reader's cell links in bytes as KiB)."""
    out = tmp_path / "tjunction.png"
    result = meray_cli("render", external("openfoam-tjunction"), "--array", "p", "--size",
                       "64x64", "-o", out)
    assert result.returncode == 0, result.stderr
    size = re.search(r"([0-9.]+) (KiB|MiB) in VTK arrays", result.stdout)
    assert size, result.stdout
    kib = float(size.group(1)) * (1024 if size.group(2) == "MiB" else 1)
    assert 300 < kib < 2048, result.stdout
    assert "lost rays: 0, missing rays: 0" in result.stdout, result.stdout


@pytest.mark.parametrize("name,path", [
    ("pvtu", ("paraview", "tjunction.pvtu")),
    ("cgns", ("paraview", "tjunction.cgns.gz")),
    ("exodus", ("paraview", "tjunction.e.gz")),
])
def test09_paraviews_files_of_the_case(tmp_path, name, path):
    """The TJunction flow as ParaView 5.11 writes it: a .pvtu of two pieces written on two MPI
    ranks (the points they share joined again), CGNS and Exodus II. Each is the OpenFOAM case:
    the same points and cells, the same cell pressures, and path lengths the oracle computes
    on the case (1e-9 of the diagonal)."""
    file = unpacked(tmp_path, *path) if path[-1].endswith(".gz") else external(*path)
    is_the_case(meray.data.read_grid(file), "p", tmp_path)


def test10_fluent_case_and_data(tmp_path):
    """The TJunction flow as a Fluent case and data pair, written by OpenFOAM's
    foamMeshToFluent and foamDataToFluent (renamed to one base name, as VTK's reader wants):
    the case's cells, its PRESSURE the case's p (the .dat's ASCII rounding: 1e-6), path
    lengths exact by the oracle on the case."""
    unpacked(tmp_path, "fluent-tjunction", "TJunction.dat.gz")
    grid = meray.data.read_grid(unpacked(tmp_path, "fluent-tjunction", "TJunction.cas.gz"))
    is_the_case(grid, "PRESSURE", tmp_path)
