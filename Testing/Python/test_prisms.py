"""Pentagonal and hexagonal prisms (issue 24 item 3), rendered natively: their pentagons and
hexagons crossed as the fans from their smallest point id, as hexahedra split their quads, so
that neighbours agree on every face.

Judged by the exact oracle on honeycombs of prisms and wedges with warped caps and sides and
shuffled point ids (the fans start anywhere), against VTK's own tetrahedralisation of the same
mesh rendered by meray's tetrahedral walk, and through the command line.
"""

import numpy as np
import pytest

import meray
import oracle_scenes
from cell_scenes import render  # noqa: F401
from conftest import meray_cli
from meray.vtkcompat import cell_types_array
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

SIZE = 160
WEDGE, PENTAGONAL_PRISM, HEXAGONAL_PRISM = 13, 15, 16


def tetrahedralised(grid):
    f = vtkDataSetTriangleFilter()
    f.SetInputData(grid)
    f.TetrahedraOnlyOn()
    f.Update()
    return f.GetOutput()


@pytest.mark.parametrize("mode", ["ME", "EME"])
@pytest.mark.parametrize("parallel", [False, True], ids=["perspective", "parallel"])
def test01_warped_prisms_are_exact(tmp_path, mode, parallel):
    """honeycomb(3, 3, warp=0.15): 6 wedges, 6 pentagonal and 12 hexagonal prisms a layer,
    warped inner layers. The oracle finds 0 wrong and 0 missing pixels (1e-9 of the diagonal),
    no ray is lost or missing, and the counts per type are the mesh's."""
    grid = meray.data.honeycomb(3, 3, warp=0.15)
    camera = meray.fit_camera(grid.GetBounds(), 27.0, 19.0, parallel=parallel)
    m, _, length = render(grid, camera, mode)
    exact, unbalanced = oracle_scenes.exact_lengths(grid, camera, SIZE, SIZE, m.GetRayOffset(),
                                                    str(tmp_path))
    j = oracle_scenes.judge(exact, length, 1e-9 * oracle_scenes.diagonal(grid.GetBounds()))
    assert j.covered > 5000 and unbalanced == 0 and j.wrong == 0 and j.missing == 0, j.summary()
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
    types = vtk_to_numpy(cell_types_array(grid))
    for kind in (WEDGE, PENTAGONAL_PRISM, HEXAGONAL_PRISM):
        assert m.GetNumberOfCellsOfType(kind) == int((types == kind).sum()) > 0


@pytest.mark.parametrize("interpolation", ["faces", "native"])
def test02_equals_vtks_tetrahedralisation(interpolation):
    """A planar honeycomb and vtkDataSetTriangleFilter's tetrahedra of it (with the repeated-
    point tetrahedra it leaves in prisms: rendered as the flat cells they are): the same path
    lengths (1e-9 of the diagonal) and, for a linear field, which every interpolation
    reproduces, the same image (1e-5)."""
    grid = meray.data.honeycomb(3, 2)
    tets = tetrahedralised(grid)
    camera = meray.fit_camera(grid.GetBounds(), 27.0, 19.0)
    m, image, length = render(grid, camera, interpolation=interpolation, scalars="linear")
    t, tet_image, tet_length = render(tets, camera, interpolation=interpolation,
                                      scalars="linear")
    tolerance = 1e-9 * oracle_scenes.diagonal(grid.GetBounds())
    assert (length > 0).sum() > 5000
    assert np.abs(length - tet_length).max() <= tolerance
    assert np.abs(image - tet_image).max() <= 1e-5, float(np.abs(image - tet_image).max())
    assert m.GetLastLostRayCount() == t.GetLastLostRayCount() == 0


def test03_native_interpolation_is_vtks_pentagonal_prism():
    """One pentagonal prism laid on VTK's parametric cell (so parametric and world coordinates
    agree), random vertex scalars, parallel rays along z: the scalar is linear along each ray,
    so with an opacity linear in the scalar the optical depth is the opacity at mid-height, and
    each pixel's alpha must be 1 - exp(-kappa(s(x, y, 1/2))) with s from VTK's own
    vtkPentagonalPrism interpolation functions (1e-5: VTK's constants carry six digits). The
    faces interpolation (linear on the fan's triangles) differs there by far more."""
    from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkPentagonalPrism, vtkUnstructuredGrid
    from vtkmodules.vtkRenderingCore import vtkCamera

    cell = vtkPentagonalPrism()
    pcoords = cell.GetParametricCoords()
    grid = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetDataTypeToDouble()
    for k in range(10):
        pts.InsertNextPoint(pcoords[3 * k], pcoords[3 * k + 1], pcoords[3 * k + 2])
    grid.SetPoints(pts)
    grid.InsertNextCell(PENTAGONAL_PRISM, 10, list(range(10)))
    values = np.random.default_rng(7).uniform(0.0, 1.0, 10)
    s = vtkDoubleArray()
    s.SetName("s")
    for v in values:
        s.InsertNextValue(float(v))
    grid.GetPointData().SetScalars(s)
    camera = vtkCamera()
    camera.ParallelProjectionOn()
    camera.SetPosition(0.5, 0.5, 5.0)
    camera.SetFocalPoint(0.5, 0.5, 0.5)
    camera.SetViewUp(0.0, 1.0, 0.0)
    camera.SetParallelScale(0.55)
    camera.SetClippingRange(1.0, 10.0)

    def alpha(native):
        m = meray.vtkMERayVolumeMapper()
        m.SetInputData(grid)
        if native:
            m.SetCellInterpolationToNative()
            m.SetCellInterpolationTolerance(1e-6)
        m.SetMaximumOpacity(1.0)
        # Opacity 0 at s = 0 to 1 at s = 1 per unit length (the scalar opacity unit distance).
        prop = meray.transfer_property([(0.0, (1, 1, 1)), (1.0, (1, 1, 1))],
                                       [(0.0, 0.0), (1.0, 1.0)], 1.0)
        image, length = meray.render_array(m, meray.make_volume(m, prop), camera, 64, 64,
                                           path_length=True)
        return image[..., 3], length, m

    native, length, m = alpha(True)
    faces, _, _ = alpha(False)
    view = oracle_scenes.view_of(grid, camera, 64, 64, m.GetRayOffset())
    inside = length > 0.999
    assert inside.sum() > 1000
    expected = np.zeros_like(native)
    weights = [0.0] * 10
    for r, c in zip(*np.nonzero(inside)):
        # The camera looks down -z from above the centre: view x, y are world x, y - 1/2.
        x = 0.5 + view.x0 + (c + view.offset) * view.dx
        y = 0.5 + view.y0 + (63 - r + view.offset) * view.dy
        cell.InterpolateFunctions([x, y, 0.5], weights)
        kappa = float(np.dot(weights, values))
        expected[r, c] = 1.0 - np.exp(-kappa * length[r, c])
    error = np.abs(native - expected)[inside].max()
    assert error <= 1e-5, error
    assert np.abs(faces - expected)[inside].max() > 100 * error


def test04_command_line_renders_and_counts_prisms(tmp_path):
    """A .vtu of prisms: `meray info` names them, `meray render` writes the image with no lost
    ray (before: "cells are not linear 3D cells ... re-run with --tetrahedralize")."""
    path = tmp_path / "honeycomb.vtu"
    w = vtkXMLUnstructuredGridWriter()
    w.SetFileName(str(path))
    w.SetInputData(meray.data.honeycomb(3, 2, warp=0.1))
    assert w.Write() == 1
    info = meray_cli("info", path)
    assert info.returncode == 0, info.stderr
    assert "cells:    wedge 6, pentagonalprism 6, hexagonalprism 12" in info.stdout, info.stdout
    out = tmp_path / "prisms.png"
    result = meray_cli("render", path, "--size", "64x64", "-o", out)
    assert result.returncode == 0, result.stderr
    assert "6 wedges, 6 pentagonal prisms, 12 hexagonal prisms" in result.stdout, result.stdout
    assert "lost rays: 0, missing rays: 0" in result.stdout, result.stdout
    assert out.stat().st_size > 0


def test05_collapsed_prisms_are_the_cells_they_make(tmp_path):
    """A hexagonal prism with two neighbouring corners merged on both caps is a pentagonal
    prism, a pentagonal prism so merged a hexahedron: rendered as those cells (the oracle on
    the proper cells finds nothing wrong) with a warning that counts them."""
    from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

    def polygon_prism(n, merged):
        angles = np.arange(n) * 2 * np.pi / n
        ring = [(np.cos(a) * (1 + 0.1 * k), np.sin(a) * (1 - 0.05 * k)) for k, a in
                enumerate(angles)]
        xyz = [(x, y, 0.0) for x, y in ring] + [(0.9 * x + 0.1, 0.9 * y, 1.2) for x, y in ring]
        g = vtkUnstructuredGrid()
        pts = vtkPoints()
        for p in xyz:
            pts.InsertNextPoint(p)
        g.SetPoints(pts)
        ids = list(range(2 * n))
        if merged:  # corner 1 onto corner 0, on both caps
            ids[1], ids[n + 1] = 0, n
            g.InsertNextCell({6: HEXAGONAL_PRISM, 5: PENTAGONAL_PRISM}[n], 2 * n, ids)
        else:
            keep = [k for k in range(n) if k != 1]
            kind = {5: PENTAGONAL_PRISM, 4: 12}[n - 1]
            g.InsertNextCell(kind, 2 * (n - 1), keep + [k + n for k in keep])
        s = vtkDoubleArray()
        s.SetName("s")
        for p in xyz:
            s.InsertNextValue(p[0] + p[2])
        g.GetPointData().SetScalars(s)
        return g

    for n, proper_type in ((6, PENTAGONAL_PRISM), (5, 12)):
        collapsed, proper = polygon_prism(n, True), polygon_prism(n, False)
        camera = meray.fit_camera(proper.GetBounds(), 27.0, 19.0)
        m, image, length = render(collapsed, camera)
        _, reference, _ = render(proper, camera)
        exact, unbalanced = oracle_scenes.exact_lengths(proper, camera, SIZE, SIZE,
                                                        m.GetRayOffset(), str(tmp_path))
        j = oracle_scenes.judge(exact, length,
                                1e-9 * oracle_scenes.diagonal(proper.GetBounds()))
        assert j.covered > 3000 and unbalanced == 0 and j.wrong == 0 and j.missing == 0, \
            j.summary()
        assert m.GetNumberOfCellsOfType(proper_type) == 1
        assert np.abs(image - reference).max() <= 1e-5



@pytest.mark.parametrize("mode", ["ME", "EME"])
def test06_eye_inside_the_prisms(tmp_path, mode):
    """A perspective eye inside the warped honeycomb (at z = 1.41, in a prism of the middle
    layer) looking across it with a 70-degree view: every ray starts in the prism holding the
    eye, and the oracle finds every path exact."""
    from vtkmodules.vtkRenderingCore import vtkCamera

    grid = meray.data.honeycomb(3, 3, warp=0.15)
    b = grid.GetBounds()
    eye = ((b[0] + b[1]) / 2 + 0.13, (b[2] + b[3]) / 2 + 0.07, 1.41)
    camera = vtkCamera()
    camera.SetPosition(*eye)
    camera.SetFocalPoint(eye[0] + 3.0, eye[1] + 1.0, eye[2] + 0.4)
    camera.SetViewUp(0.0, 0.0, 1.0)
    camera.SetViewAngle(70.0)
    camera.SetClippingRange(0.001, 100.0)
    m, _, length = render(grid, camera, mode)
    exact, unbalanced = oracle_scenes.exact_lengths(grid, camera, SIZE, SIZE, m.GetRayOffset(),
                                                    str(tmp_path))
    j = oracle_scenes.judge(exact, length, 1e-9 * oracle_scenes.diagonal(grid.GetBounds()))
    assert j.covered == SIZE * SIZE and unbalanced == 0 and j.wrong == 0, j.summary()
    assert m.GetLastLostRayCount() == 0 and m.GetLastMissingRayCount() == 0
