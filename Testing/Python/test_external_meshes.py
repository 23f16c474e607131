"""Meshes written by other people's tools (issue 24 item 7): OpenFOAM (a tutorial case, its
polyhedral dual, its EnSight export), CalculiX (20-node hexahedra, wedges) and gmsh (tetrahedra
and wedges), from the examples those tools ship (Data/external/README.md). Each is read as a
user reads it and rendered through RenderToImage; the exact oracle judges the path lengths.
"""

import os

import numpy as np
import pytest

import meray
import oracle_scenes
from test_prisms import render
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkIdList
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

SIZE = 160
HEXAHEDRON, POLYHEDRON = 12, 42


def external(*parts):
    return os.path.join(meray.data.data_dir(), "external", *parts)


def with_z(grid):
    """``grid`` with point scalars ``s`` = z (meshes without results have no array)."""
    z = vtk_to_numpy(grid.GetPoints().GetData())[:, 2].astype(np.float64)
    array = numpy_to_vtk(np.ascontiguousarray(z), deep=1)
    array.SetName("s")
    grid.GetPointData().AddArray(array)
    return grid


def volume_cells(grid):
    """The 3D cells of ``grid`` (readers keep surface and line elements beside them)."""
    out = vtkUnstructuredGrid()
    out.SetPoints(grid.GetPoints())
    out.GetPointData().ShallowCopy(grid.GetPointData())
    for c in range(grid.GetNumberOfCells()):
        if grid.GetCell(c).GetCellDimension() == 3:
            ids = vtkIdList()
            grid.GetCellPoints(c, ids)
            out.InsertNextCell(grid.GetCellType(c), ids)
    return out


def judged(grid, oracle_grid, tmp_path, scalars="s", tolerance=1e-9):
    camera = meray.fit_camera(grid.GetBounds(), 27.0, 19.0)
    m, image, length = render(grid, camera, scalars=scalars)
    exact, unbalanced = oracle_scenes.exact_lengths(oracle_grid, camera, SIZE, SIZE,
                                                    m.GetRayOffset(), str(tmp_path))
    j = oracle_scenes.judge(exact, length, tolerance)
    assert unbalanced == 0 and j.missing == 0, j.summary()
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
    return m, length, j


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
    grid = meray.data.read_grid(external("ensight-tjunction", "TJunction.case"))
    case = meray.data.read_grid(external("openfoam-tjunction"))
    assert grid.GetNumberOfCells() == 3875
    ensight_p = vtk_to_numpy(grid.GetCellData().GetArray("p"))
    case_p = vtk_to_numpy(case.GetCellData().GetArray("p"))
    assert np.abs(np.sort(ensight_p) - np.sort(case_p)).max() <= 1e-6 * np.abs(case_p).max()
    tolerance = 1e-9 * oracle_scenes.diagonal(case.GetBounds())
    _, _, j = judged(with_z(grid), with_z(case), tmp_path, tolerance=tolerance)
    assert j.covered > 1500 and j.wrong == 0, j.summary()


def test04_calculix_quadratic_hexahedra(tmp_path):
    """CalculiX's 560 C3D20R hexahedra, rendered without a flag as linear pieces of their
    nodes: against the oracle on their corner hexahedra, only rays through the curved faces
    differ (the mid-edge nodes sit up to 0.0096 off the chords): no pixel missing, 97 % exact,
    none off by more than 0.1 (paths up to 7.6 long)."""
    grid = with_z(meray.data.read_grid(external("calculix", "solverfile.inp")))
    corners = vtkUnstructuredGrid()
    corners.SetPoints(grid.GetPoints())
    corners.GetPointData().ShallowCopy(grid.GetPointData())
    for c in range(grid.GetNumberOfCells()):
        ids = vtkIdList()
        grid.GetCellPoints(c, ids)
        corners.InsertNextCell(HEXAHEDRON, 8, [ids.GetId(k) for k in range(8)])
    m, length, j = judged(grid, corners, tmp_path)
    assert j.covered > 3000 and j.wrong <= 0.03 * j.covered, j.summary()
    _, _, loose = judged(grid, corners, tmp_path, tolerance=0.1)
    assert loose.wrong == 0, loose.summary()
    assert m.GetNumberOfSubdividedCellsOfType(25) == 560  # VTK_QUADRATIC_HEXAHEDRON


@pytest.mark.parametrize("name,path", [("calculix wedges", ("calculix", "c3d6.inp")),
                                       ("gmsh tetrahedra and wedges", ("gmsh", "t3.msh"))])
def test05_linear_meshes_are_exact(tmp_path, name, path):
    """CalculiX's C3D6 wedges and gmsh's extrusion tutorial (tetrahedra and wedges, with its
    surface and line elements left out by the mapper): exact by the oracle."""
    grid = with_z(meray.data.read_grid(external(*path)))
    volume = volume_cells(grid)
    tolerance = 1e-9 * oracle_scenes.diagonal(volume.GetBounds())
    _, _, j = judged(grid, volume, tmp_path, tolerance=tolerance)
    assert j.covered > 1000 and j.wrong == 0, j.summary()
