"""Hexahedra, mixed and overlapping meshes through vtkMERayVolumeMapper.

The combustion chamber as its 43,008 hexahedra against its 215,040-tetrahedron version (counts,
images, interpolation error against a densely sub-stepped reference), the two versions
overlapping in one grid against the parts rendered alone and composited analytically, and the
bundled mixed mesh of every linear cell type.
"""

import numpy as np
import pytest

import meray
from meray.options import MODES
from vtkmodules.vtkCommonDataModel import (
    VTK_HEXAHEDRON,
    VTK_PYRAMID,
    VTK_TETRA,
    VTK_WEDGE,
)
from vtkmodules.vtkCommonTransforms import vtkTransform
from vtkmodules.vtkFiltersCore import vtkAppendFilter
from vtkmodules.vtkFiltersGeneral import vtkTransformFilter

SIZE = 256
DIMS = (57, 33, 25)  # the PLOT3D block's points per direction


@pytest.fixture(scope="module")
def chamber_hex():
    return meray.data.combustion_chamber(tetrahedra=False)


@pytest.fixture(scope="module")
def chamber_tet():
    return meray.data.combustion_chamber()


def make_mapper(grid, mode="EME", native=False, tolerance=None, subdivisions=None):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetMode(MODES[mode])
    m.SetNumberOfThreads(2)
    if native:
        m.SetCellInterpolationToNative()
    if tolerance is not None:
        m.SetCellInterpolationTolerance(tolerance)
    if subdivisions is not None:
        m.SetCellMaximumSubdivisions(subdivisions)
    return m


def render(m, prop, cam, size=SIZE, **kw):
    vol = meray.make_volume(m, prop)
    return meray.render_array(m, vol, cam, size, size, **kw)


def chamber_view(tools, grid):
    prop = tools.make_property(grid.GetPointData().GetScalars().GetRange(), 1.0, 1.0)
    cam = tools.camera(grid.GetBounds(), -40.0, 25.0, False, zoom=1.3)
    return prop, cam


def test01_statistics(chamber_hex, chamber_tet, figures):
    # Counts of the structured block, computed from its dimensions alone.
    nx, ny, nz = DIMS
    cells = (nx - 1) * (ny - 1) * (nz - 1)
    faces = nx * (ny - 1) * (nz - 1) + (nx - 1) * ny * (nz - 1) + (nx - 1) * (ny - 1) * nz
    boundary_faces = 2 * ((ny - 1) * (nz - 1) + (nx - 1) * (nz - 1) + (nx - 1) * (ny - 1))
    points = nx * ny * nz
    boundary_points = points - (nx - 2) * (ny - 2) * (nz - 2)
    m = make_mapper(chamber_hex)
    counts = [0] * 5
    assert m.ComputeMeshStatistics(counts) == 1
    assert counts == [points, boundary_points, faces, boundary_faces, cells]
    assert counts == [47025, 7810, 132928, 7808, 43008]
    assert m.GetNumberOfCellsOfType(VTK_HEXAHEDRON) == 43008
    assert m.GetNumberOfCellsOfType(VTK_TETRA) == 0
    hex_neighbors = m.GetNeighborBytes()
    # Tetrahedralised: 5 tetrahedra per hexahedron, each boundary quad split in two, and the
    # thesis' Table 3 row.
    t = make_mapper(chamber_tet)
    tet_counts = [0] * 5
    assert t.ComputeMeshStatistics(tet_counts) == 1
    assert tet_counts == [47025, 7810, 437888, 15616, 215040]
    assert tet_counts[4] == 5 * cells and tet_counts[3] == 2 * boundary_faces
    assert t.GetNumberOfCellsOfType(VTK_TETRA) == 215040
    # Neighbours: 6 per hexahedron (4 per tetrahedron), packed in 2 bytes each (the block's
    # cell order keeps neighbour ids within 32,767 of each other), 3 bytes of padding, plus
    # the boundary triangles' int32 keys. Unpacked: 4 bytes each.
    w = m.GetNeighborBytesPerFace()
    assert w == 2 and t.GetNeighborBytesPerFace() == 2
    assert hex_neighbors == w * 6 * cells + 3 + 4 * 2 * boundary_faces
    assert t.GetNeighborBytes() == w * 4 * 215040 + 3 + 4 * 15616
    unpacked = make_mapper(chamber_tet)
    unpacked.SetPackNeighbors(0)
    assert unpacked.ComputeMeshStatistics(tet_counts) == 1
    assert unpacked.GetNeighborBytesPerFace() == 4
    assert unpacked.GetNeighborBytes() == 4 * 4 * 215040 + 3 + 4 * 15616
    figures("hex/tet neighbour bytes", f"{hex_neighbors / cells:.1f} B/hex, "
            f"{t.GetNeighborBytes() / 215040:.1f} B/tet")


def test02_hex_versus_tet_image(chamber_hex, chamber_tet, tools, figures):
    # The same chamber, the same camera: the hexahedral version interpolates linearly between
    # the entry and exit faces (the thesis) or trilinearly, the tetrahedral one linearly in
    # each of the 5 tetrahedra per hexahedron, so images differ where the field curves inside
    # a cell; boundaries differ only in how non-planar boundary quads are split.
    prop, cam = chamber_view(tools, chamber_hex)
    tet = render(make_mapper(chamber_tet), prop, cam)
    results = {}
    for name, native in (("faces", False), ("native", True)):
        m = make_mapper(chamber_hex, native=native)
        hexa = render(m, prop, cam)
        assert m.GetLastLostRayCount() == 0
        assert m.GetLastMissingRayCount() == 0
        mask = tools.covered(tet, hexa)
        both = tools.covered(tet) & tools.covered(hexa)
        rmse = tools.rmse(hexa, tet, mask) * 255
        worst = float(np.abs(hexa - tet)[mask].max()) * 255
        results[name] = (rmse, worst)
        figures(f"hex ({name}) vs tet image", f"RMSE {rmse:.3f}/255, max {worst:.2f}/255 over "
                f"{int(mask.sum())} px, {int(mask.sum() - both.sum())} px covered by one only")
        # Silhouettes agree to within a few pixels (boundary quad splits).
        assert mask.sum() - both.sum() <= 0.002 * mask.sum()
    # Thresholds: the values measured at this size and view (RMSE faces 0.78/255, native
    # 0.57/255; max 21.5/255 and 13.0/255), rounded up.
    assert results["faces"][0] <= 0.85 and results["faces"][1] <= 24.0
    assert results["native"][0] <= 0.62 and results["native"][1] <= 14.0


def test03_interpolation_error(chamber_hex, tools, figures):
    # Against a reference sub-stepped 81 times per cell with no tolerance: the face
    # interpolation (the thesis) and the native one at its default tolerance.
    prop, cam = chamber_view(tools, chamber_hex)
    ref_mapper = make_mapper(chamber_hex, native=True, tolerance=0.0, subdivisions=3)
    reference = render(ref_mapper, prop, cam)
    assert ref_mapper.GetLastLostRayCount() == 0
    assert ref_mapper.GetLastMissingRayCount() == 0
    mask = tools.covered(reference)
    errors = {}
    for name, native in (("faces", False), ("native", True)):
        m = make_mapper(chamber_hex, native=native)
        image = render(m, prop, cam)
        d = np.abs(image - reference)[mask] * 255
        errors[name] = (float(np.sqrt(np.mean(d * d))), float(np.percentile(d, 99)),
                        float(d.max()))
        figures(f"hex {name} interpolation vs reference", "RMSE {:.4f}/255, 99th pct {:.4f}/255,"
                " max {:.3f}/255".format(*errors[name]) + f", {m.GetLastCellPieceCount():,} pieces")
    # Native interpolation converges to the reference; faces interpolation does not.
    assert errors["native"][2] < 0.5
    assert errors["native"][0] < 0.25 * errors["faces"][0]
    assert errors["faces"][2] > 1.0


def _shifted(grid, dx):
    transform = vtkTransform()
    transform.Translate(dx, 0.0, 0.0)
    f = vtkTransformFilter()
    f.SetTransform(transform)
    f.SetInputData(grid)
    f.Update()
    return f.GetOutput()


def test04_overlapping_hex_and_tet(chamber_hex, chamber_tet, tools, figures):
    # The hexahedral chamber and the tetrahedral one shifted by a fifth of its length, in one
    # grid (unconnected, overlapping): with a constant attenuation sigma the picture must be
    # 1 - exp(-sigma (L1 + L2)) from the parts' own path lengths, whatever their depth order.
    b = chamber_hex.GetBounds()
    shifted = _shifted(chamber_tet, 0.2 * (b[1] - b[0]))
    append = vtkAppendFilter()
    append.AddInputData(chamber_hex)
    append.AddInputData(shifted)
    append.Update()
    both = append.GetOutput()
    assert both.GetNumberOfCells() == 43008 + 215040
    sigma, unit = 0.05, 1.0
    scalars = chamber_hex.GetPointData().GetScalars().GetRange()
    prop = tools.constant_property(scalars, sigma, unit)
    cam = tools.camera(both.GetBounds(), 90.0, 10.0, False)  # looking along x: deep overlap
    lengths = []
    for grid in (chamber_hex, shifted, both):
        m = make_mapper(grid)
        m.SetMaximumOpacity(1.0)
        image, length = render(m, prop, cam, size=128, path_length=True)
        assert m.GetLastLostRayCount() == 0
        assert m.GetLastMissingRayCount() == 0
        lengths.append((image, length))
    (_, l1), (_, l2), (image, l12) = lengths
    overlap = (l1 > 0) & (l2 > 0)
    assert overlap.sum() > 2000
    np.testing.assert_allclose(l12, l1 + l2, rtol=1e-5, atol=1e-5)
    expected = 1.0 - np.exp(-sigma * (l1 + l2) / unit)
    np.testing.assert_allclose(image[..., 3], expected, rtol=0, atol=2e-6)
    figures("overlapping hex + tet chambers", f"{int(overlap.sum())} px through both, max "
            f"|alpha - analytic| {float(np.abs(image[..., 3] - expected).max()):.2e}")


def test05_mixed_cells(tools, figures):
    # Data/mixed_cells.vtu: hexahedra with curved faces, pyramids, wedges and tetrahedra over
    # [0, 5] x [0, 3] x [0, 3]. Seen along z every covered pixel's path is the box's depth 3.
    grid = meray.data.mixed_cells()
    m = make_mapper(grid)
    counts = [0] * 5
    assert m.ComputeMeshStatistics(counts) == 1
    assert [m.GetNumberOfCellsOfType(t) for t in (VTK_HEXAHEDRON, VTK_WEDGE, VTK_PYRAMID,
                                                  VTK_TETRA)] == [18, 18, 63, 90]
    assert counts[4] == 189 and counts[3] == 105 and counts[1] == 80 and counts[0] == 114
    prop = tools.make_property(grid.GetPointData().GetScalars().GetRange(), 1.0, 2.0)
    cam = tools.camera(grid.GetBounds(), 0.0, 0.0, True, zoom=0.8)
    images = {}
    for mode in ("EME", "ME"):
        for native in (False, True):
            mm = make_mapper(grid, mode=mode, native=native)
            image, length = render(mm, prop, cam, size=96, path_length=True)
            assert mm.GetLastLostRayCount() == 0
            assert mm.GetLastMissingRayCount() == 0
            covered = length > 0
            assert covered.sum() > 1500
            np.testing.assert_allclose(length[covered], 3.0, rtol=1e-6)
            images[(mode, native)] = image
    for native in (False, True):
        np.testing.assert_allclose(images[("ME", native)], images[("EME", native)], atol=1e-6)
    difference = float(np.abs(images[("EME", True)] - images[("EME", False)]).max()) * 255
    figures("mixed cells", f"faces vs native interpolation max {difference:.2f}/255")


def test06_2d_cells_left_out(tools, figures):
    # The mixed mesh with triangles, a quad and vertices appended: they are left out with one
    # warning, and cell scalars are gathered for the 3D cells, so the picture is the pure
    # mesh's exactly.
    from vtkmodules.vtkCommonCore import vtkCommand
    from vtkmodules.vtkCommonDataModel import VTK_QUAD, VTK_TRIANGLE, VTK_VERTEX

    pure = meray.data.mixed_cells()
    polluted = vtkUnstructuredGridCopy(pure)
    region = polluted.GetCellData().GetArray("region")
    for cell_type, ids in ((VTK_TRIANGLE, [0, 1, 2]), (VTK_VERTEX, [5]), (VTK_QUAD, [0, 1, 4, 3]),
                           (VTK_TRIANGLE, [3, 4, 5])):
        polluted.InsertNextCell(cell_type, len(ids), ids)
        region.InsertNextValue(99)  # would show if the scalars were not gathered
    assert polluted.GetNumberOfCells() == pure.GetNumberOfCells() + 4
    images = []
    warnings = []
    for grid in (pure, polluted):
        m = make_mapper(grid)
        m.SetScalarModeToUseCellFieldData()
        m.SelectScalarArray("region")
        m.AddObserver(vtkCommand.WarningEvent, lambda obj, event, calldata=None:
                      warnings.append(obj.GetClassName()))
        prop = tools.constant_property((0.0, 3.0), 0.3)
        prop.GetRGBTransferFunction().AddRGBPoint(3.0, 1.0, 0.2, 0.1)
        cam = tools.camera(grid.GetBounds(), 30.0, 20.0, False)
        images.append(render(m, prop, cam, size=96))
        assert m.GetLastLostRayCount() == 0
        assert m.GetLastMissingRayCount() == 0
    assert len(warnings) == 1
    assert float(np.abs(images[0] - images[1]).max()) == 0.0
    assert tools.covered(images[0]).sum() > 2000


def vtkUnstructuredGridCopy(grid):
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

    out = vtkUnstructuredGrid()
    out.DeepCopy(grid)
    return out


def test07_three_hexahedra(hexahedra, tools):
    # Data/ugrid.vtk (the 3-hexahedron grid of ../shared/data, cell scalars elem_val): rendered
    # natively, ME = EME; with a point scalar linear in x added, the face and the native
    # (trilinear) interpolation agree, the field being linear in these boxes.
    from vtkmodules.vtkCommonCore import vtkDoubleArray

    assert [hexahedra.GetCellType(c) for c in range(3)] == [VTK_HEXAHEDRON] * 3
    grid = vtkUnstructuredGridCopy(hexahedra)
    x = vtkDoubleArray()
    x.SetName("x")
    for p in range(grid.GetNumberOfPoints()):
        x.InsertNextValue(grid.GetPoint(p)[0])
    grid.GetPointData().AddArray(x)
    cam = tools.camera(grid.GetBounds(), 30.0, 20.0, False)
    unit = 0.2 * tools.diagonal(grid.GetBounds())
    images = {}
    for array, association in (("elem_val", "cell"), ("x", "point")):
        prop = tools.make_property((0.0, 13.0) if array == "x" else (1.0, 3.0), 1.0, unit)
        for mode in ("EME", "ME"):
            for native in (False, True):
                m = make_mapper(grid, mode=mode, native=native)
                if association == "cell":
                    m.SetScalarModeToUseCellFieldData()
                else:
                    m.SetScalarModeToUsePointFieldData()
                m.SelectScalarArray(array)
                image, length = render(m, prop, cam, size=64, path_length=True)
                assert m.GetLastLostRayCount() == 0
                assert m.GetLastMissingRayCount() == 0
                assert m.GetNumberOfCellsOfType(VTK_HEXAHEDRON) == 3
                assert (length > 0).sum() > 500
                assert length.max() <= tools.diagonal(grid.GetBounds()) * (1 + 1e-6)
                images[(array, mode, native)] = image
        for native in (False, True):
            np.testing.assert_allclose(images[(array, "ME", native)],
                                       images[(array, "EME", native)], atol=1e-6)
    np.testing.assert_allclose(images[("x", "EME", True)], images[("x", "EME", False)],
                               atol=1e-5)


def test08_collapsed_hexahedra(tools):
    # The mixed mesh with every wedge and pyramid written as a hexahedron with repeated points
    # (as exported meshes do): rendered as wedges and pyramids, with one warning, the same
    # picture and path lengths.
    from vtkmodules.vtkCommonCore import vtkCommand
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

    pure = meray.data.mixed_cells()
    collapsed = vtkUnstructuredGrid()
    collapsed.SetPoints(pure.GetPoints())
    collapsed.GetPointData().ShallowCopy(pure.GetPointData())
    collapsed.Allocate(pure.GetNumberOfCells())
    for c in range(pure.GetNumberOfCells()):
        ids = [pure.GetCell(c).GetPointId(k) for k in range(pure.GetCell(c).GetNumberOfPoints())]
        cell_type = pure.GetCellType(c)
        if cell_type == VTK_WEDGE:
            a, b, cc, d, e, f = ids
            cell_type, ids = VTK_HEXAHEDRON, [a, b, cc, cc, d, e, f, f]
        elif cell_type == VTK_PYRAMID:
            cell_type, ids = VTK_HEXAHEDRON, ids[:4] + [ids[4]] * 4
        collapsed.InsertNextCell(cell_type, len(ids), ids)
    prop = tools.make_property(pure.GetPointData().GetScalars().GetRange(), 1.0, 2.0)
    cam = tools.camera(pure.GetBounds(), 35.0, 25.0, False)
    warnings = []
    results = []
    for grid in (pure, collapsed):
        m = make_mapper(grid, native=True)
        m.AddObserver(vtkCommand.WarningEvent,
                      lambda obj, event, calldata=None: warnings.append(event))
        image, length = render(m, prop, cam, size=80, path_length=True)
        assert m.GetLastLostRayCount() == 0
        assert m.GetLastMissingRayCount() == 0
        assert m.GetNumberOfCellsOfType(VTK_WEDGE) == 18
        assert m.GetNumberOfCellsOfType(VTK_PYRAMID) == 63
        results.append((image, length))
    assert len(warnings) == 1
    np.testing.assert_allclose(results[1][1], results[0][1], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(results[1][0], results[0][0], atol=1e-6)


def test09_tangled_hexahedra_warned(chamber_hex, hexahedra, tools):
    # A hexahedron folding through itself (two vertex ids swapped: a bow tie) has no inside:
    # the mapper counts such cells with exact predicates and warns. The bundled combustion
    # chamber has 2 of them (the same cells become the 2 inverted tetrahedra of its
    # tetrahedralised version); the 3-hexahedron grid and the mixed mesh none.
    from vtkmodules.vtkCommonCore import vtkCommand
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

    def count(grid):
        warnings = []
        m = make_mapper(grid)
        m.AddObserver(vtkCommand.WarningEvent, lambda obj, event, calldata=None: warnings.append(event))
        assert m.ComputeMeshStatistics([0] * 5) == 1
        return m.GetNumberOfTangledCells(), len(warnings)

    assert count(hexahedra) == (0, 0)
    assert count(meray.data.mixed_cells()) == (0, 0)
    assert count(chamber_hex) == (2, 1)
    tangled = vtkUnstructuredGrid()
    tangled.SetPoints(hexahedra.GetPoints())
    tangled.GetPointData().ShallowCopy(hexahedra.GetPointData())
    tangled.Allocate(hexahedra.GetNumberOfCells())
    for c in range(hexahedra.GetNumberOfCells()):
        ids = [hexahedra.GetCell(c).GetPointId(k) for k in range(8)]
        if c == 1:
            ids[0], ids[1] = ids[1], ids[0]
        tangled.InsertNextCell(VTK_HEXAHEDRON, 8, ids)
    assert count(tangled) == (1, 1)
