"""Mesh files in the formats FEM and CFD codes write (issue 24 item 1), read through VTK's own
readers and meshio into one grid, and rendered as the mesh they hold.

The files are made at test time by those libraries' own writers (VTK's Exodus II and parallel
XML writers, meshio's gmsh, Abaqus, Nastran and MED writers) from meshes with every linear cell
kind and point and cell arrays; read back, the grid must be the mesh written: the same points
once each (blocks and pieces joined where they meet), the same cells, and the same picture
(tolerance 1e-5; the oracle judges the merged pieces' path lengths).
"""

import os

import numpy as np
import pytest

import meray
from meray.vtkcompat import cell_types_array
import oracle_scenes
from conftest import meray_cli
from meray import formats
from vtkmodules.util.numpy_support import vtk_to_numpy

SIZE = 128


def picture(grid, array="s"):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    m.SetMaximumOpacity(1.0)
    m.SetScalarModeToUsePointFieldData()
    m.SelectScalarArray(array)
    lo, hi = grid.GetPointData().GetArray(array).GetRange()
    prop = meray.transfer_property([(lo, (1, 0.5, 0.2)), (hi, (0.2, 0.5, 1))],
                                   [(lo, 0.2), (hi, 1.0)], 0.5)
    camera = meray.fit_camera(grid.GetBounds(), 27.0, 19.0)
    image, length = meray.render_array(m, meray.make_volume(m, prop), camera, SIZE, SIZE,
                                       path_length=True)
    assert m.GetLastLostRayCount() == 0
    return image, length, camera, m


def same_picture(a, b):
    image_a, _, _, _ = picture(a)
    image_b, _, _, _ = picture(b)
    assert (image_a[..., 3] > 0.01).sum() > 2000, "the view must cover > 2000 pixels"
    assert np.abs(image_a - image_b).max() <= 1e-5, float(np.abs(image_a - image_b).max())


def written(writer, data, path):
    """``data`` written to ``path`` by the VTK writer ``writer``; the path as a string."""
    writer.SetFileName(str(path))
    writer.SetInputData(data)
    assert writer.Write() == 1, f"{writer.GetClassName()} could not write {path}"
    return str(path)


def cell_types(grid):
    return np.bincount(vtk_to_numpy(cell_types_array(grid)), minlength=16)


@pytest.fixture(scope="module")
def mixed():
    """Every linear cell kind sharing faces, point array s and cell array region."""
    return meray.data.mixed_box(3, warp=0.0)


def test01_exodus_blocks_are_merged(tmp_path, mixed):
    """VTK's Exodus II writer puts each cell kind in an element block (4 here); the reader's
    blocks are merged and their shared nodes joined: 114 points as written, the cells by
    kind, both arrays, the same picture; one block by --block."""
    from vtkmodules.vtkIOExodus import vtkExodusIIWriter

    path = written(vtkExodusIIWriter(), mixed, tmp_path / "mixed.e")
    read = formats.read(path)
    grid = read.grid
    assert grid.GetNumberOfPoints() == mixed.GetNumberOfPoints() == 114
    assert np.array_equal(cell_types(grid), cell_types(mixed))
    assert grid.GetPointData().GetArray("s") is not None and grid.GetCellData().GetArray("region") is not None
    assert read.notes and read.notes[0].startswith("merged 4 blocks"), read.notes
    same_picture(grid, mixed)
    one = formats.read(path, blocks=["1"]).grid
    assert 0 < one.GetNumberOfCells() < mixed.GetNumberOfCells()
    with pytest.raises(ValueError, match="--block 9: no such block"):
        formats.read(path, blocks=["9"])
    with pytest.raises(ValueError, match="--time 2: the file has 1 time steps"):
        formats.read(path, time=2)


def test02_pvtu_pieces_are_joined(tmp_path):
    """Three pieces of a tetrahedralised image written by VTK's parallel XML writer (each
    piece with its own copy of the points it shares): joined again (343 points), and the
    oracle finds every pixel's path length exact, so no seam is left between pieces."""
    from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter
    from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
    from vtkmodules.vtkIOParallelXML import vtkXMLPUnstructuredGridWriter

    source = vtkRTAnalyticSource()
    source.SetWholeExtent(-3, 3, -3, 3, -3, 3)
    tri = vtkDataSetTriangleFilter()
    tri.SetInputConnection(source.GetOutputPort())
    path = str(tmp_path / "rt.pvtu")
    writer = vtkXMLPUnstructuredGridWriter()
    writer.SetFileName(path)
    writer.SetInputConnection(tri.GetOutputPort())
    writer.SetNumberOfPieces(3)
    writer.SetStartPiece(0)
    writer.SetEndPiece(2)
    assert writer.Write() == 1
    read = formats.read(path)
    assert read.grid.GetNumberOfPoints() == 343 and read.grid.GetNumberOfCells() == 1080
    assert read.notes == ["pieces merged: 84 points they shared joined, 343 points"], read.notes
    _, length, camera, m = picture(read.grid, "RTData")
    exact, unbalanced = oracle_scenes.exact_lengths(read.grid, camera, SIZE, SIZE,
                                                    m.GetRayOffset(), str(tmp_path))
    j = oracle_scenes.judge(exact, length, 1e-9 * oracle_scenes.diagonal(read.grid.GetBounds()))
    assert j.covered > 2000 and j.wrong == 0 and j.missing == 0 and unbalanced == 0, j.summary()


def test03_vtm_blocks_are_merged(tmp_path, mixed):
    """A multi-block file of two halves of the mixed box (cut between cells): one grid again."""
    from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet
    from vtkmodules.vtkIOXML import vtkXMLMultiBlockDataWriter

    blocks = vtkMultiBlockDataSet()
    for b, half in enumerate(halves(mixed)):
        blocks.SetBlock(b, half)
    path = written(vtkXMLMultiBlockDataWriter(), blocks, tmp_path / "halves.vtm")
    read = formats.read(path)
    assert read.grid.GetNumberOfPoints() == mixed.GetNumberOfPoints()
    assert read.notes[0].startswith("merged 2 blocks"), read.notes
    same_picture(read.grid, mixed)


@pytest.mark.parametrize("name, extension", [("gmsh", ".msh"), ("abaqus", ".inp"),
                                             ("nastran", ".bdf"), ("med", ".med")])
def test04_meshio_formats(tmp_path, mixed, name, extension):
    """The mixed box written by meshio in each format and read back through meshio: the same
    points and cells by kind; where the format keeps point data (gmsh, MED) the same picture."""
    import meshio

    xyz = vtk_to_numpy(mixed.GetPoints().GetData()).astype(np.float64)
    blocks = meshio_blocks(mixed)
    if name == "abaqus":  # meshio writes no Abaqus pyramids
        blocks = [b for b in blocks if b[0] != "pyramid"]
    s = vtk_to_numpy(mixed.GetPointData().GetArray("s")).astype(np.float64)
    path = str(tmp_path / f"mixed{extension}")
    mesh = meshio.Mesh(xyz, blocks, point_data={"s": s})
    # gmsh 2.2 needs no entity tags for several cell kinds; its reader is the same one.
    meshio.write(path, mesh, file_format="gmsh22" if name == "gmsh" else name)
    read = formats.read(path)
    assert read.notes[0] == f"read by meshio as {name}", read.notes
    assert read.grid.GetNumberOfPoints() == mixed.GetNumberOfPoints()
    written = np.zeros(16, dtype=int)
    for meshio_type, data in blocks:
        written[{"tetra": 10, "hexahedron": 12, "wedge": 13, "pyramid": 14}[meshio_type]] = len(data)
    assert np.array_equal(cell_types(read.grid), written)
    if name == "abaqus":
        return
    if read.grid.GetPointData().GetArray("s") is not None:
        same_picture(read.grid, mixed)
    else:
        assert name in ("abaqus", "nastran"), f"{name} should keep the point data"


def test05_unknown_and_damaged_files_say_why(tmp_path):
    with pytest.raises(ValueError, match="unknown file type"):
        formats.detect(str(tmp_path / "mesh.xyz"))
    with pytest.raises(ValueError, match="unknown format 'fortran'"):
        formats.detect("mesh.e", "fortran")
    damaged = tmp_path / "damaged.e"
    damaged.write_bytes(b"CDF\x01" + b"\x00" * 100)
    with pytest.raises(ValueError, match="damaged.e"):
        formats.read(str(damaged))
    broken = tmp_path / "broken.msh"
    broken.write_text("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2\n")
    with pytest.raises(ValueError, match="meshio could not read it as gmsh"):
        formats.read(str(broken))


def test06_cli_renders_an_exodus_file_and_says_what_it_merged(tmp_path, mixed):
    """`meray render mixed.e` (no option): rendered, with a note line for the merge; a damaged
    Exodus file is one line and exit 1."""
    from vtkmodules.vtkIOExodus import vtkExodusIIWriter

    path = written(vtkExodusIIWriter(), mixed, tmp_path / "mixed.e")
    out = tmp_path / "mixed.png"
    result = meray_cli("render", path, "--array", "s", "--size", "64x64", "-o", str(out))
    assert result.returncode == 0, result.stderr
    assert "note:     merged 4 blocks" in result.stdout, result.stdout
    assert os.path.getsize(out) > 100
    damaged = tmp_path / "damaged.e"
    damaged.write_bytes(open(path, "rb").read()[:300])
    result = meray_cli("render", str(damaged), "-o", str(tmp_path / "x.png"))
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 1 and len(lines) == 1 and "damaged.e" in lines[0], result.stderr
    assert "Traceback" not in result.stderr


def meshio_blocks(grid):
    """The linear cells of ``grid`` as meshio cell blocks."""
    types = vtk_to_numpy(cell_types_array(grid))
    offsets = vtk_to_numpy(grid.GetCells().GetOffsetsArray())
    conn = vtk_to_numpy(grid.GetCells().GetConnectivityArray())
    blocks = []
    for vtk_type, meshio_type in ((10, "tetra"), (12, "hexahedron"), (13, "wedge"), (14, "pyramid")):
        ids = np.flatnonzero(types == vtk_type)
        if len(ids):
            blocks.append((meshio_type, np.array([conn[offsets[c]:offsets[c + 1]] for c in ids])))
    return blocks


@pytest.mark.parametrize("name, path, collapsed", [("avsucd", "mixed.avs.inp", 0),
                                                   ("tecplot", "mixed.dat", 99)])
def test07_vtk_readers_of_avs_ucd_and_tecplot(tmp_path, mixed, name, path, collapsed):
    """AVS UCD and Tecplot ASCII files (written by meshio) read by VTK's own readers. Tecplot's
    finite-element zone has one cell kind, so meshio writes every cell as a hexahedron with
    repeated corners (FEBRICK): rendered as the cells they collapse to, the picture is the
    mixed mesh's (1e-5)."""
    import meshio

    xyz = vtk_to_numpy(mixed.GetPoints().GetData()).astype(np.float64)
    s = vtk_to_numpy(mixed.GetPointData().GetArray("s")).astype(np.float64)
    full = str(tmp_path / path)
    meshio.write(full, meshio.Mesh(xyz, meshio_blocks(mixed), point_data={"s": s}),
                 file_format=name)
    grid = formats.read(full, format=name if name == "avsucd" else None).grid
    assert grid.GetNumberOfCells() == mixed.GetNumberOfCells()
    if collapsed:
        assert cell_types(grid)[12] == mixed.GetNumberOfCells(), "all written as hexahedra"
    else:
        assert np.array_equal(cell_types(grid), cell_types(mixed))
    same_picture(grid, mixed)


def halves(grid):
    """The two halves (by cell id) of ``grid`` as vtkUnstructuredGrids, each with its own
    copy of the points it uses."""
    from meray.vtkcompat import extract_cells
    from vtkmodules.vtkCommonCore import vtkIdList

    out = []
    half = grid.GetNumberOfCells() // 2
    for ids in (range(half), range(half, grid.GetNumberOfCells())):
        extract = extract_cells()
        extract.SetInputData(grid)
        keep = vtkIdList()
        for c in ids:
            keep.InsertNextId(c)
        extract.SetCellList(keep)
        extract.Update()
        out.append(extract.GetOutput())
    return out


@pytest.mark.parametrize("kind", ["multiblock", "partitioned", "collection"])
def test08_composite_input_through_the_merge_filter(mixed, kind):
    """Issue 24 item 5: a vtkMultiBlockDataSet, vtkPartitionedDataSet or
    vtkPartitionedDataSetCollection of unstructured grids rendered as one volume in VTK
    Python, through meray.vtkMERayMergeBlocks in the pipeline: the points the halves share are
    joined (the whole mesh's count again) and the picture is the whole mesh's (1e-5)."""
    from vtkmodules.vtkCommonDataModel import (
        vtkMultiBlockDataSet, vtkPartitionedDataSet, vtkPartitionedDataSetCollection)

    a, b = halves(mixed)
    if kind == "multiblock":
        data = vtkMultiBlockDataSet()
        data.SetBlock(0, a)
        data.SetBlock(1, b)
    else:
        parts = vtkPartitionedDataSet()
        parts.SetPartition(0, a)
        parts.SetPartition(1, b)
        data = parts
        if kind == "collection":
            data = vtkPartitionedDataSetCollection()
            data.SetPartitionedDataSet(0, parts)
    merge = meray.vtkMERayMergeBlocks()
    merge.SetInputData(data)
    merge.Update()
    assert merge.GetNumberOfMergedBlocks() == 2
    shared = a.GetNumberOfPoints() + b.GetNumberOfPoints() - mixed.GetNumberOfPoints()
    assert shared > 0 and merge.GetNumberOfJoinedPoints() == shared
    assert merge.GetOutput().GetNumberOfPoints() == mixed.GetNumberOfPoints()
    m = meray.vtkMERayVolumeMapper()
    m.SetInputConnection(merge.GetOutputPort())
    m.SetScalarModeToUsePointFieldData()
    m.SelectScalarArray("s")
    lo, hi = mixed.GetPointData().GetArray("s").GetRange()
    prop = meray.transfer_property([(lo, (1, 0.5, 0.2)), (hi, (0.2, 0.5, 1))],
                                   [(lo, 0.2), (hi, 1.0)], 0.5)
    camera = meray.fit_camera(mixed.GetBounds(), 27.0, 19.0)
    image = meray.render_array(m, meray.make_volume(m, prop), camera, SIZE, SIZE)
    m2 = meray.vtkMERayVolumeMapper()
    m2.SetInputData(mixed)
    m2.SetScalarModeToUsePointFieldData()
    m2.SelectScalarArray("s")
    reference = meray.render_array(m2, meray.make_volume(m2, prop), camera, SIZE, SIZE)
    assert (reference[..., 3] > 0.01).sum() > 2000
    assert np.abs(image - reference).max() <= 1e-5, float(np.abs(image - reference).max())


def test09_merge_by_node_numbers_keeps_every_other_array():
    """Found by review: a node-number array before other point arrays made the merge copy each
    array into its neighbour and the last past its end (a segfault). Two tetrahedra sharing
    the face with node numbers 1, 2, 3, each block with the numbers first and two arrays after:
    5 points joined by their numbers, T and U the nodes' own values, the numbers not passed on."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import VTK_TETRA, vtkMultiBlockDataSet, vtkUnstructuredGrid

    corners = {0: (0, 0, 0), 1: (1, 0, 0), 2: (0, 1, 0), 3: (0, 0, 1), 4: (1, 1, 1)}
    blocks = vtkMultiBlockDataSet()
    for b, nodes in enumerate(([0, 1, 2, 3], [1, 2, 3, 4])):
        grid = vtkUnstructuredGrid()
        points = vtkPoints()
        for n in nodes:
            points.InsertNextPoint(corners[n])
        grid.SetPoints(points)
        grid.InsertNextCell(VTK_TETRA, 4, [0, 1, 2, 3])
        for name, values in (("GlobalNodeId", np.array(nodes, dtype=np.int64)),
                             ("T", np.array(nodes, dtype=np.float64) + 0.5),
                             ("U", 10.0 * np.array(nodes, dtype=np.float64))):
            array = numpy_to_vtk(values, deep=True)
            array.SetName(name)
            grid.GetPointData().AddArray(array)
        blocks.SetBlock(b, grid)
    merge = meray.vtkMERayMergeBlocks()
    merge.SetInputData(blocks)
    merge.Update()
    out = merge.GetOutput()
    assert out.GetNumberOfPoints() == 5 and merge.GetNumberOfJoinedPoints() == 3
    assert out.GetPointData().GetArray("GlobalNodeId") is None
    t = vtk_to_numpy(out.GetPointData().GetArray("T"))
    u = vtk_to_numpy(out.GetPointData().GetArray("U"))
    assert np.array_equal(t, np.arange(5) + 0.5) and np.array_equal(u, 10.0 * np.arange(5)), (t, u)


def test10_block_by_index_is_one_block(tmp_path, mixed):
    """Found by review: --block 1 on a multi-block file of unnamed blocks took two (one by its
    name, its flat index, and one by its position). Names of unnamed blocks are their
    positions now, and a value picks one block: by name, else by position."""
    from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet
    from vtkmodules.vtkIOXML import vtkXMLMultiBlockDataWriter

    blocks = vtkMultiBlockDataSet()
    for b in range(3):
        blocks.SetBlock(b, mixed)
    path = written(vtkXMLMultiBlockDataWriter(), blocks, tmp_path / "three.vtm")
    one = formats.read(path, blocks=["1"])
    assert one.grid.GetNumberOfCells() == mixed.GetNumberOfCells(), one.notes
    with pytest.raises(ValueError, match="--block 3: no such block"):
        formats.read(path, blocks=["3"])
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    with pytest.raises(ValueError, match="--time 2: a VTK XML unstructured grid file has one"):
        formats.read(written(vtkXMLUnstructuredGridWriter(), mixed, tmp_path / "m.vtu"), time=2)
