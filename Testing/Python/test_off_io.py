"""vtkMERayOFFReader / vtkMERayOFFWriter: the thesis' and ZSweep's OFF-like volume format.

Literal files with tetrahedra and hexahedra mixed, comments and the OFF line; every malformed
case with its one-line message and an empty output; write -> read round trips of the bundled
grids that give the same points, cells and scalars and the same image, bit for bit."""

import os
import re
import sys

build = os.environ.get("MERAY_BUILD")
if build:
    sys.path.insert(0, os.path.join(build, "lib", "python3", "dist-packages"))

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import meray  # noqa: E402
from meray.vtkcompat import cell_types_array  # noqa: E402
from vtkmodules.util.misc import calldata_type  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.util.vtkConstants import VTK_STRING  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand, vtkIdList  # noqa: E402
from vtkmodules.vtkCommonDataModel import (  # noqa: E402
    VTK_HEXAHEDRON, VTK_TETRA, VTK_VOXEL, vtkUnstructuredGrid)
from vtkmodules.vtkFiltersCore import vtkCellDataToPointData  # noqa: E402



class vtkErrorCode:
    """vtkErrorCode.h's values (the class is not wrapped in Python)."""

    NoError = 0
    CannotOpenFileError = 20002
    FileFormatError = 20005
    NoFileNameError = 20006


# A tetrahedron and a hexahedron that share no vertex (two parts), two scalars, the OFF line,
# comments at line starts and ends, a blank line.
MIXED = """\
# two parts: a tetrahedron and a hexahedron
OFF
# scalars: density temperature
12 2   # vertices cells
0 0 0 0.5 10
1 0 0 1.5 11
0 1 0 2.5 12
0 0 1 3.5 13

3 0 0 -1 20
4 0 0 -2 21
4 1 0 -3 22
3 1 0 -4 23
3 0 1 -5 24
4 0 1 -6 25
4 1 1 -7 26
3 1 1 -8 27
0 1 2 3
# the hexahedron: bottom face, then the top face above it
4 5 6 7 8 9 10 11
"""

TET = "0.0 0.0 0.0 1.0\n1.0 0.0 0.0 2.0\n0.0 1.0 0.0 3.0\n0.0 0.0 1.0 4.0\n"

# (file text, message after "PATH: ").
MALFORMED = [
    ("4 1\n" + TET + "0 1 2 3\n0 1 2 3\n",
     "line 7: more data after the 4 vertices and 1 cell the header declares"),
    ("5 1\n" + TET + "0 1 2 3\n",
     "line 7 (end of file): the file ends after 0 of the 1 cell the header declares"),
    ("3 1\n" + TET + "0 1 2 3\n",
     "line 5: cell 0: '0.0' is not a vertex id (a non-negative integer)"),
    ("4 1\n" + TET + "0 1 2 4\n",
     "line 6: cell 0: vertex id 4 is out of range (the vertex ids are 0 to 3)"),
    ("4 1\n" + TET + "0 1 2 3 0\n",
     "line 6: cell 0 has 5 vertex ids; expected 4 (tetrahedron) or 8 (hexahedron)"),
    ("4 1\n0 0 0 1\n1 0 zero 2\n0 1 0 3\n0 0 1 4\n0 1 2 3\n",
     "line 3: vertex 1: 'zero' is not a finite number"),
    ("4 1\n" + TET + "0 1 x 3\n",
     "line 6: cell 0: 'x' is not a vertex id (a non-negative integer)"),
    ("4 1\n0.0 0.0 0.0 1.0\n1.0 0.0 0.0 2.0\n0.0 1.0 0.0 3.0\n",
     "line 5 (end of file): the file ends after 3 of the 4 vertices the header declares"),
    ("4 1\n" + TET + "0 1 2",
     "line 6: cell 0 has 3 vertex ids; expected 4 (tetrahedron) or 8 (hexahedron)"),
    ("1000000000000 1000000000000\n" + TET + "0 1 2 3\n",
     "line 1: the header declares 1000000000000 vertices and 1000000000000 cells, more than "
     "a file of 100 bytes can hold"),
]


def _message(text):
    """The message of an error or warning event's text, "ERROR: In FILE, line N\nvtkClass
    (0x...): MESSAGE\n\n", which must be one line."""
    lines = text.strip("\n").split("\n")
    assert len(lines) == 2 and ", line " in lines[0], text
    head, sep, message = lines[1].partition("): ")
    assert sep and " (0x" in head, text
    return message


def _catch(obj):
    """Returns (errors, warnings) lists of obj's event messages; the observers keep them off
    stderr."""
    errors, warnings = [], []

    @calldata_type(VTK_STRING)
    def on_error(o, e, text):
        errors.append(_message(text))

    @calldata_type(VTK_STRING)
    def on_warning(o, e, text):
        warnings.append(_message(text))

    obj.AddObserver(vtkCommand.ErrorEvent, on_error)
    obj.AddObserver(vtkCommand.WarningEvent, on_warning)
    return errors, warnings


def read(path):
    reader = meray.vtkMERayOFFReader()
    errors, _ = _catch(reader)
    reader.SetFileName(str(path))
    reader.Update()
    return reader, reader.GetOutput(), errors


def write(grid, path, names=True):
    writer = meray.vtkMERayOFFWriter()
    errors, warnings = _catch(writer)
    writer.SetInputData(grid)
    writer.SetFileName(str(path))
    writer.SetWriteArrayNames(names)
    ok = writer.Write()
    return writer, ok, errors, warnings


def cell_arrays(grid):
    cells = grid.GetCells()
    return (vtk_to_numpy(cell_types_array(grid)), vtk_to_numpy(cells.GetOffsetsArray()),
            vtk_to_numpy(cells.GetConnectivityArray()))


def test01_mixed_tets_hexes_comments_and_off_line(tmp_path):
    path = tmp_path / "mixed.off"
    path.write_text(MIXED)
    reader, grid, errors = read(path)
    assert errors == [] and reader.GetLastErrorMessage() == ""
    assert reader.GetErrorCode() == vtkErrorCode.NoError
    assert reader.CanReadFile(str(path)) == 1
    assert grid.GetNumberOfPoints() == 12 and grid.GetNumberOfCells() == 2
    types, offsets, connectivity = cell_arrays(grid)
    assert types.tolist() == [VTK_TETRA, VTK_HEXAHEDRON]
    assert offsets.tolist() == [0, 4, 12]
    assert connectivity.tolist() == list(range(12))
    points = vtk_to_numpy(grid.GetPoints().GetData())
    assert points.dtype == np.float64
    assert points[6].tolist() == [4.0, 1.0, 0.0]
    data = grid.GetPointData()
    assert data.GetNumberOfArrays() == 2
    assert data.GetScalars().GetName() == "density"
    assert vtk_to_numpy(data.GetArray("density")).tolist() == [
        0.5, 1.5, 2.5, 3.5, -1, -2, -3, -4, -5, -6, -7, -8]
    assert vtk_to_numpy(data.GetArray("temperature")).tolist() == list(range(10, 14)) + list(
        range(20, 28))
    # The hexahedron comes out in VTK's order: a unit cube with positive volume.
    hexahedron = grid.GetCell(1)
    assert hexahedron.GetCellType() == VTK_HEXAHEDRON
    assert abs(_hexahedron_volume(points[connectivity[4:12]]) - 1.0) <= 1e-12


def _hexahedron_volume(corners):
    """Volume of a hexahedron in VTK's order from the 6 tetrahedra around its 0-6 diagonal;
    negative when the order is mirrored."""
    tets = [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)]
    total = 0.0
    for a, b, c, d in tets:
        total += np.dot(np.cross(corners[b] - corners[a], corners[c] - corners[a]),
                        corners[d] - corners[a]) / 6.0
    return total


@pytest.mark.parametrize("text,message", MALFORMED, ids=range(len(MALFORMED)))
def test02_malformed_files(tmp_path, text, message):
    path = tmp_path / "bad.off"
    path.write_text(text)
    reader, grid, errors = read(path)
    expected = f"{path}: {message}"
    assert errors == [expected], errors
    assert reader.GetLastErrorMessage() == expected
    assert reader.GetErrorCode() == vtkErrorCode.FileFormatError
    assert grid.GetNumberOfPoints() == 0 and grid.GetNumberOfCells() == 0
    assert grid.GetPointData().GetNumberOfArrays() == 0
    with pytest.raises(ValueError, match="^" + re.escape(expected) + "$"):
        meray.data.read_grid(str(path))


def test03_failed_read_after_good_read_is_empty(tmp_path):
    good, bad = tmp_path / "good.off", tmp_path / "bad.off"
    good.write_text(MIXED)
    bad.write_text("4 1\n" + TET + "0 1 2 3 4 5\n")
    reader = meray.vtkMERayOFFReader()
    errors, _ = _catch(reader)
    reader.SetFileName(str(good))
    reader.Update()
    assert reader.GetOutput().GetNumberOfCells() == 2
    reader.SetFileName(str(bad))
    reader.Update()
    assert reader.GetOutput().GetNumberOfCells() == 0
    assert reader.GetOutput().GetNumberOfPoints() == 0
    assert errors == [f"{bad}: line 6: cell 0 has 6 vertex ids; expected 4 (tetrahedron) or 8 "
                      "(hexahedron)"]


def test04_missing_files_and_other_formats(tmp_path):
    reader, grid, errors = read(tmp_path / "none.off")
    assert errors == [f"{tmp_path / 'none.off'}: cannot open the file"]
    assert reader.GetErrorCode() == vtkErrorCode.CannotOpenFileError
    assert grid.GetNumberOfCells() == 0
    reader = meray.vtkMERayOFFReader()
    assert reader.CanReadFile(os.path.join(meray.data.data_dir(), "ugrid.vtk")) == 0
    assert reader.CanReadFile(os.path.join(meray.data.data_dir(), "mixed_cells.vtu")) == 0
    assert reader.CanReadFile(str(tmp_path)) == 0
    errors, _ = _catch(reader)
    reader.Update()
    assert errors == ["no file name set"]
    assert reader.GetErrorCode() == vtkErrorCode.NoFileNameError


def _tets_and_hexes():
    """The tetrahedra and hexahedra of Data/mixed_cells.vtu (the other cells dropped, their
    points kept unused): unconnected parts with curved hexahedron faces, point scalars s and
    cell scalars region."""
    grid = meray.data.mixed_cells()
    out = vtkUnstructuredGrid()
    out.SetPoints(grid.GetPoints())
    out.GetPointData().ShallowCopy(grid.GetPointData())
    region = grid.GetCellData().GetArray("region")
    kept = region.NewInstance()
    kept.SetName("region")
    ids = vtkIdList()
    for c in range(grid.GetNumberOfCells()):
        if grid.GetCellType(c) in (VTK_TETRA, VTK_HEXAHEDRON):
            grid.GetCellPoints(c, ids)
            out.InsertNextCell(grid.GetCellType(c), ids)
            kept.InsertNextTuple1(region.GetTuple1(c))
    out.GetCellData().AddArray(kept)
    return out


def _point_scalars(grid):
    """Cell scalars as point scalars (the format holds point scalars only), 0 at points no cell
    uses: VTK 9.1's vtkCellDataToPointData leaves those uninitialised, which the writer refuses
    when the heap happens to hold a NaN there (test08 did, after an unrelated change)."""
    convert = vtkCellDataToPointData()
    convert.SetInputData(grid)
    convert.Update()
    out = vtkUnstructuredGrid()
    out.DeepCopy(convert.GetOutput())
    out.GetCellData().Initialize()
    used = np.zeros(out.GetNumberOfPoints(), dtype=bool)
    used[vtk_to_numpy(out.GetCells().GetConnectivityArray())] = True
    for k in range(grid.GetCellData().GetNumberOfArrays()):
        converted = out.GetPointData().GetArray(grid.GetCellData().GetArrayName(k))
        if converted is not None:
            vtk_to_numpy(converted)[~used] = 0
    return out


def _render(grid, size=96):
    mapper = meray.vtkMERayVolumeMapper()
    mapper.SetInputData(grid)
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    volume = meray.make_volume(mapper, meray.default_property(
        (lo, hi), opacity=0.8, unit_distance=0.3 * grid.GetLength()))
    camera = meray.fit_camera(volume.GetBounds(), azimuth=30, elevation=20)
    return meray.render_array(mapper, volume, camera, size, size)


ROUND_TRIPS = {
    "tets_and_hexes": lambda: _tets_and_hexes(),
    "combustion_chamber_hexahedra": lambda: meray.data.combustion_chamber(tetrahedra=False),
    "ugrid_hexahedra": lambda: _point_scalars(meray.data.read_grid(
        os.path.join(meray.data.data_dir(), "ugrid.vtk"))),
    "limb": lambda: _point_scalars(meray.data.limb()),
}


@pytest.mark.parametrize("name", sorted(ROUND_TRIPS))
def test05_round_trip_same_grid_and_image(tmp_path, name):
    grid = ROUND_TRIPS[name]()
    assert grid.GetNumberOfCells() > 0
    path = tmp_path / f"{name}.off"
    writer, ok, errors, warnings = write(grid, path)
    assert ok == 1 and errors == [] and writer.GetLastErrorMessage() == ""
    source = grid.GetPointData()
    expected = [f"{path}: point array '{source.GetArrayName(k)}' has "
                f"{source.GetArray(k).GetNumberOfComponents()} components: not written (the "
                "format holds scalars only)" for k in range(source.GetNumberOfArrays())
                if source.GetArray(k).GetNumberOfComponents() > 1]
    if grid.GetCellData().GetNumberOfArrays() > 0:
        expected.append(f"{path}: cell data not written (the format holds point scalars)")
    assert warnings == expected
    reader, back, errors = read(path)
    assert errors == []
    assert back.GetNumberOfPoints() == grid.GetNumberOfPoints()
    assert back.GetNumberOfCells() == grid.GetNumberOfCells()
    # Exactly the same doubles (float inputs are widened, never rounded).
    assert np.array_equal(vtk_to_numpy(back.GetPoints().GetData()),
                          vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64))
    for a, b in zip(cell_arrays(back), cell_arrays(grid)):
        assert np.array_equal(a, b)
    names = [source.GetScalars().GetName()] + [
        source.GetArrayName(k) for k in range(source.GetNumberOfArrays())
        if source.GetArray(k).GetNumberOfComponents() == 1
        and source.GetArrayName(k) != source.GetScalars().GetName()]
    assert [back.GetPointData().GetArrayName(k)
            for k in range(back.GetPointData().GetNumberOfArrays())] == names
    assert back.GetPointData().GetScalars().GetName() == names[0]
    for array in names:
        assert np.array_equal(vtk_to_numpy(back.GetPointData().GetArray(array)),
                              vtk_to_numpy(source.GetArray(array)).astype(np.float64)), array
    image, image_back = _render(grid), _render(back)
    assert image.max() > 0.05  # something was drawn
    assert np.array_equal(image, image_back)


def test06_voxels_become_hexahedra(tmp_path):
    grid = meray.data.rt_analytic(4, tetrahedra=False)
    types, offsets, connectivity = cell_arrays(grid)
    assert set(types.tolist()) == {VTK_VOXEL}
    path = tmp_path / "voxels.off"
    _, ok, errors, _ = write(grid, path)
    assert ok == 1 and errors == []
    _, back, errors = read(path)
    assert errors == []
    types_back, offsets_back, connectivity_back = cell_arrays(back)
    assert set(types_back.tolist()) == {VTK_HEXAHEDRON}
    assert np.array_equal(offsets_back, offsets)
    voxel_to_hexahedron = [0, 1, 3, 2, 4, 5, 7, 6]
    assert np.array_equal(connectivity_back.reshape(-1, 8),
                          connectivity.reshape(-1, 8)[:, voxel_to_hexahedron])
    points = vtk_to_numpy(back.GetPoints().GetData())
    for cell in connectivity_back.reshape(-1, 8)[:5]:
        assert abs(_hexahedron_volume(points[cell]) - 1.0) <= 1e-12
    # The same cells as hexahedra: the same image, within the rounding of a different walk.
    image, image_back = _render(grid), _render(back)
    assert image.max() > 0.05
    assert np.abs(image - image_back).max() <= 1e-5


def test07_writer_refuses_other_cells_and_missing_scalars(tmp_path):
    path = tmp_path / "mixed_cells.off"
    grid = meray.data.mixed_cells()
    writer, ok, errors, _ = write(grid, path)
    first = next(c for c in range(grid.GetNumberOfCells())
                 if grid.GetCellType(c) not in (VTK_TETRA, VTK_HEXAHEDRON, VTK_VOXEL))
    name = {13: "vtkWedge", 14: "vtkPyramid"}[grid.GetCellType(first)]
    expected = (f"{path}: cell {first} is a {name}; the format holds only tetrahedra and "
                "hexahedra (voxels are written as hexahedra): tetrahedralise the grid first "
                "(vtkDataSetTriangleFilter)")
    assert ok == 0 and errors == [expected]
    assert writer.GetLastErrorMessage() == expected
    assert not path.exists()
    # Tetrahedralised, the same grid is written.
    _, ok, errors, _ = write(meray.data.tetrahedralise(grid), path)
    assert ok == 1 and errors == [] and path.exists()

    path = tmp_path / "ugrid.off"
    writer, ok, errors, _ = write(
        meray.data.read_grid(os.path.join(meray.data.data_dir(), "ugrid.vtk")), path)
    assert ok == 0 and errors == [
        f"{path}: the grid has no one-component point array; the format needs at least one "
        "scalar per vertex (vtkCellDataToPointData converts cell scalars)"]
    assert not path.exists()


def test08_without_names_the_file_is_zsweeps(tmp_path):
    path = tmp_path / "bare.off"
    grid = _tets_and_hexes()
    _, ok, errors, _ = write(_point_scalars(grid), path, names=False)
    assert ok == 1 and errors == []
    lines = path.read_text().splitlines()
    assert lines[0] == f"{grid.GetNumberOfPoints()} {grid.GetNumberOfCells()}"
    assert all(len(line.split()) in (4, 5, 8) for line in lines[1:])
    _, back, errors = read(path)
    assert errors == []
    data = back.GetPointData()
    assert [data.GetArrayName(k) for k in range(data.GetNumberOfArrays())] == [
        "scalar_0", "scalar_1"]
    assert data.GetScalars().GetName() == "scalar_0"


def test09_read_grid_reads_off_files(tmp_path):
    path = tmp_path / "mixed.off"
    path.write_text(MIXED)
    grid = meray.data.read_grid(str(path))
    assert grid.GetNumberOfCells() == 2
    assert grid.GetPointData().GetScalars().GetName() == "density"


def test10_cli_renders_off_files_and_names_the_bad_line(tmp_path):
    import subprocess

    root = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    env = dict(os.environ)
    if os.environ.get("MERAY_BUILD"):
        env["MERAY_BUILD_DIR"] = os.environ["MERAY_BUILD"]

    def run(*args):
        cmd = ["env", "-u", "DISPLAY", os.path.join(root, "bin", "meray"), "render", *args]
        return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)

    good, bad = tmp_path / "mixed.off", tmp_path / "bad.off"
    good.write_text(MIXED)
    done = run(str(good), "--size", "32x32", "-o", str(tmp_path / "mixed.png"))
    assert done.returncode == 0, done.stderr
    assert "12 points, 1 tetrahedra, 1 hexahedra" in done.stdout, done.stdout
    assert (tmp_path / "mixed.png").stat().st_size > 0
    bad.write_text(MALFORMED[0][0])
    failed = run(str(bad), "--size", "32x32", "-o", str(tmp_path / "bad.png"))
    assert failed.returncode == 1
    assert failed.stderr.strip().count("\n") == 0, failed.stderr
    assert MALFORMED[0][1] in failed.stderr and failed.stderr.count(MALFORMED[0][1]) == 1
    assert not (tmp_path / "bad.png").exists()
