"""Tests of the `meray` command-line tool, run as a user would: bin/meray in a subprocess with
no DISPLAY (`env -u DISPLAY`), so they also prove that rendering needs no X server."""

import os
import shlex
import subprocess

import numpy as np
import pytest
from conftest import tet_grid
from meray.render import read_png

from cli_runs import DATA, HUGE_PIECE_VTU, LAUNCHER, assert_clean_failure, run


def assert_rendered(result, png, size, background=(0, 0, 0), min_fraction=0.05):
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Traceback" not in result.stderr
    assert "lost rays: 0, missing rays: 0" in result.stdout, result.stdout
    image = read_png(png)
    assert image.shape[:2] == (size[1], size[0])
    differs = np.any(image[..., :3] != np.asarray(background, dtype=np.uint8), axis=-1)
    assert differs.mean() > min_fraction, f"only {differs.mean():.3f} of the pixels show data"
    assert not differs.all(), "no background left: the volume is not framed"
    return image


def test01_help():
    result = run("render", "--help")
    assert result.returncode == 0, result.stderr
    assert "example" in result.stdout
    assert "bin/meray render Data/limb_ugrid.vtk --array chem_0" in result.stdout
    for option in ("--array", "--size", "--azimuth", "--elevation", "--zoom", "--parallel",
                   "--perspective", "--mode", "--integrator", "--threads", "--opacity",
                   "--range", "--background", "--frames", "--output"):
        assert option in result.stdout, option
    top = run("--help")
    assert top.returncode == 0 and "render" in top.stdout and "example" in top.stdout


def test02_help_example_works(tmp_path):
    """The example --help shows runs as printed (from a directory that has Data/)."""
    help_text = run("render", "--help").stdout
    lines = [line.strip() for line in help_text.splitlines()]
    example = next(line for line in lines if line.startswith("bin/meray render Data/"))
    args = shlex.split(example)
    assert args[0] == "bin/meray"
    os.symlink(DATA, tmp_path / "Data")
    result = run(*args[1:], cwd=tmp_path)
    out = tmp_path / args[args.index("-o") + 1]
    size = tuple(int(v) for v in args[args.index("--size") + 1].split("x"))
    assert_rendered(result, out, size)


def test03_default_render(tmp_path):
    out = tmp_path / "default.png"
    result = run("render", "--size", "96x80", "-o", str(out))
    assert_rendered(result, out, (96, 80), min_fraction=0.2)
    text = result.stdout
    assert "47,025 points, 215,040 tetrahedra" in text
    assert "Density (point data" in text
    assert "first frame" in text and "preprocess" in text
    assert "auxiliary" in text and "bytes/cell" in text
    for part in ("neighbours:", "view points:", "face cache:", "entry lists:", "copies:"):
        assert part in text, part
    assert "peak RSS" in text
    assert result.stderr == "", result.stderr


def test04_options_and_frames(tmp_path):
    out = tmp_path / "eme.png"
    result = run("render", "--width", "64", "--height", "48", "--frames", "3", "--parallel",
                 "--mode", "eme", "--integrator", "thesis", "--threads", "1",
                 "--background", "1", "1", "1", "--opacity", "2", "--range", "0.2", "0.6",
                 "--elevation", "-10", "-o", str(out))
    image = assert_rendered(result, out, (64, 48), background=(255, 255, 255))
    assert tuple(image[0, 0, :3]) == (255, 255, 255)
    text = result.stdout
    assert "later frames (2" in text
    assert "EME mode, thesis integrator, 1 thread" in text
    assert "parallel" in text
    assert "range [0.2, 0.6]" in text
    assert "0 faces" in text  # EME stores no faces


def test05_limb_cell_scalars(tmp_path):
    out = tmp_path / "limb.png"
    result = run("render", os.path.join(DATA, "limb_ugrid.vtk"), "--array", "chem_0",
                 "--size", "64x64", "-o", str(out))
    assert_rendered(result, out, (64, 64))
    assert "58,977 tetrahedra" in result.stdout
    assert "chem_0 (cell data" in result.stdout


def test06_vtu_input(tmp_path):
    """A .vtu file, with --cell choosing the association."""
    from vtkmodules.vtkIOLegacy import vtkUnstructuredGridReader
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    reader = vtkUnstructuredGridReader()
    reader.SetFileName(os.path.join(DATA, "limb_ugrid.vtk"))
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetInputConnection(reader.GetOutputPort())
    writer.SetFileName(str(tmp_path / "limb.vtu"))
    assert writer.Write() == 1
    out = tmp_path / "limb_vtu.png"
    result = run("render", str(tmp_path / "limb.vtu"), "--cell", "--size", "48x40",
                 "-o", str(out))
    assert_rendered(result, out, (48, 40))
    assert "chem_0 (cell data" in result.stdout


def test07_missing_file(tmp_path):
    result = run("render", str(tmp_path / "nothere.vtu"), "-o", str(tmp_path / "x.png"))
    assert_clean_failure(result, 1, "nothere.vtu", "no such file")
    assert not (tmp_path / "x.png").exists()


def test08_other_cells(tmp_path):
    # The 3-hexahedron grid renders natively; split into tetrahedra it renders too.
    out = tmp_path / "hex.png"
    result = run("render", os.path.join(DATA, "ugrid.vtk"), "--size", "40x40", "-o", str(out))
    assert_rendered(result, out, (40, 40))
    assert "3 hexahedra" in result.stdout
    out = tmp_path / "tets.png"
    result = run("render", os.path.join(DATA, "ugrid.vtk"), "--tetrahedralize",
                 "--size", "40x40", "-o", str(out))
    assert_rendered(result, out, (40, 40))
    assert "tetrahedralised with --tetrahedralize" in result.stdout
    # A quadratic cell and a Lagrange cell render without a flag (and with --tetrahedralize).
    from vtkmodules.vtkCommonCore import vtkPoints, vtkDoubleArray
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkUnstructuredGrid, VTK_QUADRATIC_TETRA
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter
    corners = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    mids = [(0.5, 0, 0), (0.5, 0.5, 0), (0, 0.5, 0), (0, 0, 0.5), (0.5, 0, 0.5), (0, 0.5, 0.5)]
    points = vtkPoints()
    scalars = vtkDoubleArray()
    scalars.SetName("s")
    for p in corners + mids:
        points.InsertNextPoint(p)
        scalars.InsertNextValue(sum(p))
    grid = vtkUnstructuredGrid()
    grid.SetPoints(points)
    grid.InsertNextCell(VTK_QUADRATIC_TETRA, 10, list(range(10)))
    grid.GetPointData().SetScalars(scalars)
    path = tmp_path / "quadratic.vtu"
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(grid)
    writer.Write()
    out = tmp_path / "quadratic.png"
    result = run("render", str(path), "--size", "40x40", "-o", str(out))
    assert_rendered(result, out, (40, 40))
    assert "1 QuadraticTetra cells into 8 each" in result.stdout
    grid.SetCells(71, vtkCellArray())  # VTK_LAGRANGE_TETRAHEDRON, no cells yet
    grid.InsertNextCell(71, 10, list(range(10)))
    path = tmp_path / "lagrange.vtu"
    writer.SetFileName(str(path))
    writer.SetInputData(grid)
    writer.Write()
    out = tmp_path / "lagrange-flagless.png"
    result = run("render", str(path), "--size", "40x40", "-o", str(out))
    assert_rendered(result, out, (40, 40))
    assert "1 Lagrange cells rendered as the linear cells of their node lattice" in result.stdout
    out = tmp_path / "lagrange.png"
    result = run("render", str(path), "--tetrahedralize", "--size", "40x40", "-o", str(out))
    assert_rendered(result, out, (40, 40))


def test08b_hexahedra_bundled(tmp_path):
    # The bundled combustion chamber as hexahedra, native interpolation.
    out = tmp_path / "hexa.png"
    result = run("render", "--hexahedra", "--interpolation", "native", "--size", "64x64",
                 "-o", str(out))
    assert_rendered(result, out, (64, 64))
    assert "43,008 hexahedra" in result.stdout
    assert "native interpolation" in result.stdout
    assert "lost rays: 0, missing rays: 0" in result.stdout
    result = run("render", os.path.join(DATA, "ugrid.vtk"), "--hexahedra",
                 "-o", str(tmp_path / "x.png"))
    assert_clean_failure(result, 2, "--hexahedra")


def test09_unknown_array(tmp_path):
    result = run("render", os.path.join(DATA, "limb_ugrid.vtk"), "--array", "nope",
                 "-o", str(tmp_path / "x.png"))
    assert_clean_failure(result, 1, "'nope'", "chem_0")
    result = run("render", "--array", "Density", "--cell", "-o", str(tmp_path / "x.png"))
    assert_clean_failure(result, 1, "'Density'", "cell data")


@pytest.mark.parametrize("args, needle", [
    (["--size", "0x80"], "--size"),
    (["--size", "96"], "--size"),
    (["--size", "axb"], "--size"),
    (["--size", "-5x10"], "--size"),
    (["--width", "-1"], "--width"),
    (["--threads", "-2"], "--threads"),
    (["--zoom", "0"], "--zoom"),
    (["--opacity", "-1"], "--opacity"),
    (["--frames", "0"], "--frames"),
    (["--unit-distance", "-3"], "--unit-distance"),
    (["--range", "5", "1"], "--range"),
    (["--mode", "XYZ"], "--mode"),
    (["--background", "0", "2", "0"], "--background"),
    (["--output", "image.jpg"], ".png"),
])
def test10_bad_arguments(args, needle, tmp_path):
    result = run("render", *args, cwd=tmp_path)
    assert_clean_failure(result, 2, needle)


def test11_bad_files(tmp_path):
    text = tmp_path / "mesh.txt"
    text.write_text("not a mesh\n")
    assert_clean_failure(run("render", str(text)), 1, "mesh.txt", "unknown file type", ".vtu, .vtk")
    broken = tmp_path / "broken.vtu"
    broken.write_text("<VTKFile garbage\n")
    assert_clean_failure(run("render", str(broken)), 1, "broken.vtu")
    legacy = tmp_path / "broken.vtk"
    legacy.write_text("garbage\n")
    assert_clean_failure(run("render", str(legacy)), 1, "broken.vtk")
    assert_clean_failure(run("render", str(tmp_path)), 1, "directory")
    result = run("render", "-o", str(tmp_path / "no" / "such" / "dir.png"))
    assert_clean_failure(result, 1, "does not exist")


def test12_missing_build(tmp_path):
    result = run("render", build=str(tmp_path / "no-build"))
    assert_clean_failure(result, 1)
    assert "run scripts/setup.sh first" in result.stderr
    # No subcommand: a one-line hint.
    result = run()
    assert result.returncode == 2 and "render" in result.stderr
    assert "Traceback" not in result.stderr


def _write_grid(path, points, cells, values):
    """A .vtu of tetrahedra with the point array "s"."""
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(tet_grid(points, cells, values))
    assert writer.Write() == 1


def test13_zero_volume_grid_one_warning_line(tmp_path):
    # Literal: the unit square of the plane z = 0.25 as two flat tetrahedra.
    square = [(0, 0, 0.25), (1, 0, 0.25), (1, 1, 0.25), (0, 1, 0.25), (0.5, 0.5, 0.25)]
    _write_grid(tmp_path / "flat.vtu", square, [(0, 1, 2, 4), (0, 2, 3, 4)], [1, 2, 3, 4, 5])
    result = run("render", str(tmp_path / "flat.vtu"), "--size", "32x32",
                 "-o", str(tmp_path / "flat.png"))
    assert result.returncode == 0, result.stdout + result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "zero volume" in lines[0] and "blank" in lines[0], result.stderr
    assert read_png(tmp_path / "flat.png").max() == 0


def test14_constant_field_is_a_homogeneous_medium(tmp_path):
    # A constant array gets the full --opacity (the ramp ends at its value): a picture, and a
    # note saying so, not a blank image.
    cube = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1)]
    _write_grid(tmp_path / "c.vtu", cube, [(0, 1, 2, 3), (1, 2, 3, 4)], [7.0] * 5)
    result = run("render", str(tmp_path / "c.vtu"), "--size", "48x48",
                 "-o", str(tmp_path / "c.png"))
    assert_rendered(result, tmp_path / "c.png", (48, 48))
    assert "is constant (7): rendered as a homogeneous medium" in result.stdout, result.stdout
    assert "blank" not in result.stderr, result.stderr


def test15_cell_type_without_a_vtk_cell_class(tmp_path):
    """Issue 25 item 1, the literal file: a legacy .vtk with one cell of type 200 (no VTK cell
    type) made `meray render` and `meray info` end in a traceback (`'NoneType' object has no
    attribute 'GetCellDimension'`) and the mapper segfault. Now a one-line error, exit 1."""
    path = tmp_path / "type200.vtk"
    path.write_text("# vtk DataFile Version 3.0\nbad type\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                    "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\n"
                    "CELL_TYPES 1\n200\nPOINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n"
                    "0 1 2 3\n")
    for command in ("render", "info"):
        args = [command, str(path)] + (["-o", str(tmp_path / "out.png")] if command == "render"
                                       else [])
        assert_clean_failure(run(*args), 1, "type200.vtk", "cell 0 has cell type 200",
                             "no VTK cell type")


def test16_vtu_declaring_more_than_it_holds(tmp_path):
    """Issue 25 item 3, the literal file: a 540-byte .vtu whose <Piece> declares 999,999,999,999
    points and cells made VTK's XML reader throw std::bad_alloc inside `meray render` and
    `meray info` (SIGABRT, exit 134). The declared sizes are checked against the file's size
    first: a one-line error, exit 1."""
    path = tmp_path / "huge.vtu"
    path.write_text(HUGE_PIECE_VTU)
    for command in ("render", "info"):
        args = [command, str(path)] + (["-o", str(tmp_path / "out.png")] if command == "render"
                                       else [])
        assert_clean_failure(run(*args), 1, "huge.vtu", "declares 999,999,999,999 points",
                             "damaged")


def test17_half_read_file_is_an_error(tmp_path):
    """Issue 25 item 6, the literal case: a legacy .vtk whose SCALARS hold `inf` is read in part
    (VTK's reader stops at the token and says so), and `meray render` wrote a PNG from the
    partly read array (its range was uninitialised memory) with exit 0. Any error or warning of
    the reader is now the command's error: one line with the reader's words, exit 1."""
    path = tmp_path / "infs.vtk"
    path.write_text("# vtk DataFile Version 3.0\ninf scalars\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                    "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\n"
                    "CELL_TYPES 1\n10\nPOINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n"
                    "0 inf 2 3\n")
    from meray.vtkcompat import VERSION

    # VTK 9.7's reader parses `inf` (and the array holding it is refused instead).
    reason = "holds NaN or infinite values" if VERSION >= (9, 7) else "the reader reported"
    png = tmp_path / "out.png"
    assert_clean_failure(run("render", str(path), "-o", str(png)), 1, "infs.vtk", reason)
    assert not png.exists(), "no picture from a half-read file"
    assert_clean_failure(run("info", str(path)), 1, "infs.vtk", reason)


def test18_out_of_memory(tmp_path):
    """Issue 25 item 2 through the CLI: `--size 65536x65536` passed the size check and needed
    64 GiB for the output alone; it is now refused before anything is read, with the figure.
    `--size 16384x16384` under a 1.5 GB address-space limit (prlimit) aborted with
    std::bad_alloc (exit 134); now one line saying out of memory, exit 1."""
    png = tmp_path / "big.png"
    from meray.cli import RENDER_BYTES_PER_PIXEL, _available_memory

    available = _available_memory()
    if available is not None and available >= RENDER_BYTES_PER_PIXEL * 65536 ** 2:
        pytest.skip(f"this machine has {available / 2**30:.0f} GiB available: a 65536^2 image "
                    "fits, the refusal cannot be shown here")
    line = assert_clean_failure(run("render", "--size", "65536x65536", "-o", str(png)), 1,
                                "65536 x 65536", "GiB")
    assert "available" in line, line
    env = dict(os.environ, MERAY_DATA=DATA)
    build = os.environ.get("MERAY_BUILD")
    if build:
        env["MERAY_BUILD_DIR"] = build
    limited = subprocess.run(["prlimit", f"--as={1500 * 2**20}", "env", "-u", "DISPLAY", LAUNCHER,
                              "render", "--size", "16384x16384", "--threads", "2", "-o",
                              str(png)],
                             env=env, capture_output=True, text=True, timeout=300)
    line = assert_clean_failure(limited, 1, "16384 x 16384")
    # On a machine with less than the image's 9 GiB available the early check answers first.
    assert "out of memory" in line or "available" in line, line
    assert not png.exists()


@pytest.mark.parametrize("kind", ["fifo", "dev-zero", "broken-link"])
@pytest.mark.parametrize("command", ["render", "info"])
def test19_not_a_regular_file_says_what_it_is(tmp_path, kind, command):
    """Issue 25 item 7: a FIFO, a link to /dev/zero and a link to nothing said "no such file": now one line
    that says what the path is, exit 1, and no hang (a FIFO with no writer blocks a reader)."""
    path = tmp_path / ("input.vtu" if kind != "dev-zero" else "input.vtk")
    if kind == "fifo":
        os.mkfifo(path)
        expected = "is a FIFO"
    elif kind == "dev-zero":
        os.symlink("/dev/zero", path)
        expected = "is a character device (through a link to /dev/zero)"
    else:
        os.symlink(tmp_path / "gone.vtu", path)
        expected = "a symbolic link to"
    args = [command, str(path)] + (["-o", str(tmp_path / "out.png")] if command == "render" else [])
    result = run(*args, timeout=60)
    assert result.returncode == 1, (result.returncode, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0] and "no such file" not in lines[0], lines
    import meray

    with pytest.raises((ValueError, FileNotFoundError), match=expected.split(" (")[0]):
        meray.data.read_grid(str(path))


def _legacy_42(tmp_path, binary):
    """rt_analytic(2) (27 points, 40 tetrahedra) as a legacy file of the 4.2 layout."""
    import meray
    from vtkmodules.vtkIOLegacy import vtkUnstructuredGridWriter

    path = tmp_path / ("base-binary.vtk" if binary else "base.vtk")
    writer = vtkUnstructuredGridWriter()
    writer.SetInputData(meray.data.rt_analytic(2))
    writer.SetFileName(str(path))
    writer.SetFileVersion(42)
    writer.SetFileTypeToBinary() if binary else writer.SetFileTypeToASCII()
    assert writer.Write() == 1
    return path.read_bytes()


@pytest.mark.parametrize("case, expected", [
    ("ascii-size-small", "CELLS declares 40 cells but its 150 numbers end after 30"),
    ("binary-size-big", "CELLS declares 260 numbers but its 40 cells take 200"),
    ("binary-npts-huge", "cell 0 of CELLS has 2,147,483,647 points"),
])
@pytest.mark.parametrize("command", ["render", "info"])
def test20_legacy_cell_list_that_does_not_tile(tmp_path, case, expected, command):
    """Issue 25, found by the audit of the same bug classes: a legacy .vtk (4.2 layout) whose
    CELLS line declares another number of ids than its cells hold (`CELLS 40 150` for 200 ids,
    or `CELLS 40 260` in a binary file), or whose first cell claims 0x7fffffff points, made
    VTK's reader write past its arrays: `meray render` and `info` ended in SIGSEGV (exit 139).
    Now checked before the reader: one line, exit 1."""
    import struct

    import meray

    binary = case.startswith("binary")
    data = _legacy_42(tmp_path, binary)
    assert b"CELLS 40 200" in data
    if case == "ascii-size-small":
        data = data.replace(b"CELLS 40 200", b"CELLS 40 150", 1)
    elif case == "binary-size-big":
        data = data.replace(b"CELLS 40 200", b"CELLS 40 260", 1)
    else:
        at = data.index(b"CELLS 40 200\n") + len(b"CELLS 40 200\n")
        assert struct.unpack(">i", data[at:at + 4])[0] == 4
        data = data[:at] + struct.pack(">i", 0x7FFFFFFF) + data[at + 4:]
    path = tmp_path / f"{case}.vtk"
    path.write_bytes(data)
    args = [command, str(path)] + (["-o", str(tmp_path / "out.png")] if command == "render" else [])
    result = run(*args, timeout=60)
    assert_clean_failure(result, 1, f"{case}.vtk", expected)
    with pytest.raises(ValueError, match="the file is damaged"):
        meray.data.read_grid(str(path))


def test21_view_angle_is_used(tmp_path):
    """Found by the issue 25 audit: `--view-angle 1`, `30` and `179` gave byte-identical
    images (meray.fit_camera set the angle, and VTK 9.1's ResetCamera set it back to 30).
    Now the angle holds, and the mesh still fits: a narrower angle puts the camera farther."""
    import meray

    bounds = (0.0, 1.0, 0.0, 2.0, 0.0, 3.0)
    narrow, wide = meray.fit_camera(bounds, view_angle=10.0), meray.fit_camera(bounds, view_angle=60.0)
    assert narrow.GetViewAngle() == 10.0 and wide.GetViewAngle() == 60.0
    assert narrow.GetDistance() > 3.0 * wide.GetDistance()
    images = []
    for angle in ("10", "60"):
        out = tmp_path / f"angle{angle}.png"
        result = run("render", "--size", "48x48", "--view-angle", angle, "-o", str(out))
        assert_rendered(result, out, (48, 48))
        images.append(read_png(out))
    assert np.abs(images[0].astype(int) - images[1].astype(int)).max() > 10, "the angle shows"


def _decades_grid(tmp_path, decades=6.0):
    """rt_analytic(12) with a point array 'stress' = 10^(decades * (RTData - min) / range): a
    field spanning `decades` decades, as stresses near a notch do."""
    import meray
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    grid = meray.data.rt_analytic(12)
    r = vtk_to_numpy(grid.GetPointData().GetScalars()).astype(np.float64)
    stress = numpy_to_vtk(10.0 ** (decades * (r - r.min()) / (r.max() - r.min())), deep=True)
    stress.SetName("stress")
    grid.GetPointData().AddArray(stress)
    path = tmp_path / "stress.vtu"
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(grid)
    assert writer.Write() == 1
    return path


def test22_field_spanning_decades_gets_a_log_scale(tmp_path):
    """Issue 24 item 6: a field of 6 decades rendered almost black with the linear ramp (all
    but the top decade at the bottom colour and no opacity). The default now picks a log scale
    for more than 3 decades and says so on the transfer line; the picture shows the field: far
    more pixels with colour than the linear ramp's (5,518 against 1,004 at 96², 5.5x; threshold 2x)."""
    path = _decades_grid(tmp_path)
    lit = {}
    for scale in ("auto", "linear"):
        out = tmp_path / f"{scale}.png"
        result = run("render", str(path), "--array", "stress", "--size", "96x96", "--scale", scale,
                     "-o", str(out))
        assert_rendered(result, out, (96, 96))
        transfer = next(line for line in result.stdout.splitlines() if line.startswith("transfer:"))
        expected = "log scale (6.0 decades)" if scale == "auto" else "linear scale (6.0 decades)"
        assert expected in transfer, transfer
        lit[scale] = int((read_png(out)[..., :3].max(axis=-1) > 40).sum())
    assert lit["auto"] > 2 * lit["linear"] and lit["auto"] > 500, lit


def test23_percentile_ramp_and_named_colour_maps(tmp_path):
    """--ramp percentiles puts the ramp over the 2nd to 98th percentiles (said on the transfer
    line, the range numpy's percentiles of the array); each named colour map renders and
    differs from the default; --scale log on a range reaching 0 is a one-line error."""
    import meray

    path = _decades_grid(tmp_path)
    result = run("render", str(path), "--array", "stress", "--size", "48x48", "--ramp",
                 "percentiles", "--scale", "linear", "-o", str(tmp_path / "p.png"))
    assert result.returncode == 0, result.stderr
    grid = meray.data.read_grid(str(path))
    from vtkmodules.util.numpy_support import vtk_to_numpy

    lo, hi = np.percentile(vtk_to_numpy(grid.GetPointData().GetArray("stress")), [2, 98])
    assert f"range [{lo:.6g}, {hi:.6g}] (its 2nd to 98th percentiles)" in result.stdout, result.stdout
    images = {}
    for name in ("default", "Cool to Warm", "Viridis", "Inferno"):
        out = tmp_path / f"{name.replace(' ', '_')}.png"
        result = run("render", "--size", "48x48", "--colormap", name, "-o", str(out))
        assert_rendered(result, out, (48, 48))
        assert f"colour map {name}," in result.stdout
        images[name] = read_png(out).astype(int)
    for name in ("Cool to Warm", "Viridis", "Inferno"):
        assert np.abs(images[name] - images["default"]).max() > 20, name
    result = run("render", "--scale", "log", "--range", "0", "1", "-o", str(tmp_path / "x.png"))
    assert_clean_failure(result, 1, "--scale log needs positive values")
