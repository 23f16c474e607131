"""Datasets meray ships or generates: the NASA combustion chamber, the limb mesh, analytic grids.

Every loader returns a ``vtkUnstructuredGrid`` with active scalars. Paths default to the
repository's ``Data/`` folder, whose location the build writes into the package (``MERAY_DATA``
overrides it).
"""

import math
import os
import re
import stat

from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid
from vtkmodules.vtkFiltersCore import vtkAppendFilter
from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter
from vtkmodules.vtkImagingCore import vtkImageCast, vtkRTAnalyticSource
from vtkmodules.vtkIOLegacy import vtkUnstructuredGridReader
from vtkmodules.vtkIOParallel import vtkMultiBlockPLOT3DReader
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

from . import _paths


def data_dir():
    """The folder holding meray's bundled datasets: ``MERAY_DATA``, else the one the build
    recorded in the package."""
    env = os.environ.get("MERAY_DATA")
    if env:
        return env
    if _paths.DATA_DIR and os.path.isfile(os.path.join(_paths.DATA_DIR, "combxyz.bin")):
        return _paths.DATA_DIR
    raise FileNotFoundError("meray's Data/ folder was not found; set MERAY_DATA")


def _unstructured_output(algorithm, dataset):
    """Runs a dataset -> vtkUnstructuredGrid filter and returns a detached copy of its output."""
    algorithm.SetInputData(dataset)
    algorithm.Update()
    out = vtkUnstructuredGrid()
    out.ShallowCopy(algorithm.GetOutput())
    return out


def tetrahedralise(dataset, tetrahedra_only=False):
    """Any VTK dataset split into tetrahedra (vtkDataSetTriangleFilter); with
    ``tetrahedra_only`` lower-dimensional cells are dropped instead of triangulated."""
    tri = vtkDataSetTriangleFilter()
    tri.SetTetrahedraOnly(bool(tetrahedra_only))
    return _unstructured_output(tri, dataset)


def _as_unstructured(dataset):
    return _unstructured_output(vtkAppendFilter(), dataset)


# vtkMultiBlockPLOT3DReader's scalar functions (VTK's and ParaView's numbers) and the names of
# the point arrays they compute.
PLOT3D_FUNCTIONS = {
    100: "Density",
    110: "Pressure",
    111: "PressureCoefficient",
    112: "MachNumber",
    113: "SoundSpeed",
    120: "Temperature",
    130: "Enthalpy",
    140: "InternalEnergy",
    144: "KineticEnergy",
    153: "VelocityMagnitude",
    163: "StagnationEnergy",
    170: "Entropy",
    184: "Swirl",
    211: "VorticityMagnitude",
}


def plot3d_function(function):
    """The PLOT3D scalar function number of ``function``: a number or a name as in
    PLOT3D_FUNCTIONS (case, spaces, '_' and '-' ignored: "velocity magnitude" is 153).
    Raises ValueError for an unknown one."""
    text = str(function).strip()
    if text.lstrip("-").isdigit():
        number = int(text)
        if number in PLOT3D_FUNCTIONS:
            return number
    else:
        key = re.sub(r"[\s_-]", "", text).lower()
        for number, name in PLOT3D_FUNCTIONS.items():
            if name.lower() == key:
                return number
    known = ", ".join(f"{name} {number}" for number, name in PLOT3D_FUNCTIONS.items())
    raise ValueError(f"unknown PLOT3D function '{function}' (known: {known})")


def check_file(path, expected="a mesh file"):
    """Raises, with a message that says what ``path`` is, unless it is a regular file that can
    be read: FileNotFoundError (nothing there, or a broken link), IsADirectoryError,
    ValueError for a FIFO, device or socket (readers would block on one or read /dev/zero
    forever, and none has a size to check declared counts against), PermissionError."""
    if not os.path.lexists(path):
        raise FileNotFoundError(f"{path}: no such file")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: a symbolic link to {os.readlink(path)}, which does not exist")
    mode = os.stat(path).st_mode
    if stat.S_ISDIR(mode):
        raise IsADirectoryError(f"{path}: is a directory, expected {expected}")
    if not stat.S_ISREG(mode):
        kinds = [(stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
                 (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")]
        kind = next((name for test, name in kinds if test(mode)), "not a regular file")
        target = f" (through a link to {os.path.realpath(path)})" if os.path.islink(path) else ""
        raise ValueError(f"{path}: is {kind}{target}, not a regular file: expected {expected}")
    if not os.access(path, os.R_OK):
        raise PermissionError(f"{path}: permission denied")


def read_plot3d(xyz_path, q_path, function=100, tetrahedra=True):
    """The first block of a PLOT3D XYZ + Q file pair (vtkMultiBlockPLOT3DReader, format
    detected from the files) as a vtkUnstructuredGrid whose active point scalars are the scalar
    ``function`` (a number or name, see plot3d_function()), split into tetrahedra by
    vtkDataSetTriangleFilter (default) or as hexahedra. Raises ValueError on files the reader
    rejects (missing, truncated, sizes that do not match) or a function it cannot compute."""
    from vtkmodules.vtkCommonCore import VTK_STRING, vtkCommand

    number = plot3d_function(function)
    for path in (xyz_path, q_path):
        check_file(path, "a PLOT3D file")
    reader = vtkMultiBlockPLOT3DReader()
    # Without detection a file that is not PLOT3D can crash the reader; the bundled files read
    # identically with it.
    reader.AutoDetectFormatOn()
    reader.SetXYZFileName(xyz_path)
    reader.SetQFileName(q_path)
    reader.SetScalarFunctionNumber(number)
    errors = []

    def on_error(obj, event, message=None):
        # "ERROR: In file, line N\nvtkMultiBlockPLOT3DReader (0x...): text" -> "text"
        text = " ".join(str(message or "").split())
        errors.append(text.split("): ", 1)[1] if "): " in text else text)

    on_error.CallDataType = VTK_STRING
    reader.AddObserver(vtkCommand.ErrorEvent, on_error)
    reader.Update()
    name = PLOT3D_FUNCTIONS[number]
    # VTK 9.1 computes some functions (MachNumber, VorticityMagnitude, ...) but reports
    # "No function number N" when it makes them the active scalars.
    errors = [e for e in errors if not e.startswith("No function number")]
    output = reader.GetOutput()
    block = output.GetBlock(0) if output is not None and output.GetNumberOfBlocks() else None
    if errors or block is None or block.GetNumberOfPoints() == 0:
        cause = errors[0] if errors else "no grid in the file"
        raise ValueError(f"{xyz_path} + {q_path}: cannot read PLOT3D: {cause}")
    scalars = block.GetPointData().GetArray(name)
    if scalars is None:
        raise ValueError(f"{xyz_path} + {q_path}: VTK's PLOT3D reader computed no {name} "
                         f"array for function {number}")
    lo, hi = scalars.GetRange(0)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        # 111-113 need the gas constant of an Overflow Q file; VTK fills them with +-1e38 or
        # infinities otherwise.
        raise ValueError(f"{xyz_path} + {q_path}: VTK's PLOT3D reader computed no finite {name} "
                         f"values for function {number} (range [{lo:g}, {hi:g}])")
    block.GetPointData().SetActiveScalars(name)
    return tetrahedralise(block) if tetrahedra else _as_unstructured(block)


def combustion_chamber(tetrahedra=True, scalar_function=100):
    """The NASA combustion chamber (57 x 33 x 25 PLOT3D block), Density by default.

    With ``tetrahedra`` (default) it is split by vtkDataSetTriangleFilter: 47,025 points and
    215,040 tetrahedra (the thesis' Table 3); otherwise the 43,008 hexahedra as they are.
    """
    folder = data_dir()
    return read_plot3d(os.path.join(folder, "combxyz.bin"), os.path.join(folder, "combq.bin"),
                       scalar_function, tetrahedra)


def limb():
    """The limb tetrahedral mesh: 10,926 points, 58,977 tetrahedra, cell scalars ``chem_0``."""
    return read_grid(os.path.join(data_dir(), "limb_ugrid.vtk"))


def rt_analytic(n=60, tetrahedra=True):
    """vtkRTAnalyticSource on an n^3-cell grid, tetrahedralised (5 tets per cube: n = 60 gives
    1,080,000 tetrahedra, the size of the thesis' Delta Wing)."""
    half = n // 2
    source = vtkRTAnalyticSource()
    source.SetWholeExtent(-half, n - half, -half, n - half, -half, n - half)
    cast = vtkImageCast()
    cast.SetInputConnection(source.GetOutputPort())
    cast.SetOutputScalarTypeToFloat()
    cast.Update()
    image = cast.GetOutput()
    return tetrahedralise(image) if tetrahedra else _as_unstructured(image)


class _ReaderMessages:
    """The errors and warnings a reader reports while it reads (observed, so VTK does not print
    them): a file read in part is no file read."""

    def __init__(self, reader):
        from vtkmodules.util.misc import calldata_type
        from vtkmodules.vtkCommonCore import VTK_STRING, vtkCommand

        self.messages = []

        @calldata_type(VTK_STRING)
        def record(obj, event, text):
            self.messages.append(" ".join(str(text or event).split()))

        self.reader = reader
        self.tags = [reader.AddObserver(e, record)
                     for e in (vtkCommand.ErrorEvent, vtkCommand.WarningEvent)]

    def close(self):
        for tag in self.tags:
            self.reader.RemoveObserver(tag)


def _update(reader, progress, path):
    from .merayFilters import vtkMERayGuardedUpdate

    messages = _ReaderMessages(reader)
    guard = vtkMERayGuardedUpdate()
    try:
        if progress is None:
            updated = guard.Update(reader)
        else:
            from .progress import algorithm_progress

            with algorithm_progress(reader, progress):
                updated = guard.Update(reader)
    finally:
        messages.close()
    if not updated:
        raise ValueError(f"{path}: {guard.GetLastError()}: the file is damaged, or larger than "
                         "the memory available")
    if messages.messages:
        import re

        # VTK's text: "ERROR: In <source file>, line <n>\n<class> (<address>): <message>".
        text = re.sub(r"^.*?\(0x[0-9a-fA-F]+\):\s*", "", messages.messages[0])
        # meray's own OFF reader names the file and the line already.
        raise ValueError(text if text.startswith(f"{path}:") else
                         f"{path}: the reader reported: {text}")


# The most a VTK XML file's data can be compressed (zlib's limit is about 1032:1, LZMA's more on
# constant data) and the fewest bytes a point or a cell takes uncompressed (three 1-byte values):
# a file that declares more than fits in its size this way is damaged, and VTK's XML reader
# would try to allocate what it declares (std::bad_alloc aborts the process, uncatchable here).
_XML_MAX_COMPRESSION = 10000
_XML_MIN_BYTES_PER_ITEM = 3


def _check_xml_declared_sizes(path):
    """ValueError when a .vtu's <Piece> declares more points or cells than its size can hold."""
    import re

    size = os.path.getsize(path)
    with open(path, "rb") as f:
        head = f.read(1 << 20).decode("latin-1")
    limit = size * _XML_MAX_COMPRESSION // _XML_MIN_BYTES_PER_ITEM
    for piece in re.finditer(r"<Piece\b[^>]*>", head):
        for what in ("Points", "Cells"):
            declared = re.search(rf'NumberOf{what}\s*=\s*["\']\s*(-?\d+)', piece.group(0))
            if declared and not 0 <= int(declared.group(1)) <= limit:
                raise ValueError(
                    f"{path}: declares {int(declared.group(1)):,} {what.lower()} in a "
                    f"{size:,}-byte file: the file is damaged")


def _check_legacy_cells(path):
    """ValueError when a legacy .vtk's cell list (the format before 5.0: CELLS n size, then per
    cell its point count and ids) does not hold n cells in exactly size numbers: VTK's reader
    trusts both and writes past its arrays (a segfault, or garbage cell types)."""
    import numpy as np

    with open(path, "rb") as f:
        data = f.read()
    header = re.search(rb"^CELLS[ \t]+(-?\d+)[ \t]+(-?\d+)[ \t]*\r?\n", data, re.MULTILINE)
    if not header:
        return
    cells, size = int(header.group(1)), int(header.group(2))
    start = header.end()
    if data[start:start + 7].upper() == b"OFFSETS":  # the 5.x layout: VTK checks it
        return
    if cells < 0 or size < 0 or size > len(data):
        raise ValueError(f"{path}: CELLS declares {cells:,} cells in {size:,} numbers in a "
                         f"{len(data):,}-byte file: the file is damaged")
    binary = re.search(rb"^BINARY\s*$", data[:start], re.MULTILINE) is not None
    if binary:
        raw = data[start:start + 4 * size]
        values = np.frombuffer(raw[:len(raw) - len(raw) % 4], dtype=">i4").astype(np.int64)
    else:
        text = data[start:].decode("latin-1")
        words = text.split(maxsplit=size)[:size]
        end = next((i for i, w in enumerate(words) if not w.lstrip("-").isdigit()), len(words))
        values = np.array(words[:end], dtype=np.int64)
    if len(values) < size:
        raise ValueError(f"{path}: CELLS declares {size:,} numbers for its {cells:,} cells but "
                         f"the file holds {len(values):,}: the file is damaged")
    # Each cell: its point count, then that many ids; the counts must tile the list exactly.
    first = int(values[0]) if size else 0
    if cells and size == cells * (first + 1) and np.all(values[::first + 1] == first):
        return  # every cell of one size: the common case, checked without a loop
    position = 0
    counts = values.tolist()
    for c in range(cells):
        if position >= size:
            raise ValueError(f"{path}: CELLS declares {cells:,} cells but its {size:,} numbers "
                             f"end after {c:,}: the file is damaged")
        n = counts[position]
        if n < 0 or position + 1 + n > size:
            raise ValueError(f"{path}: cell {c} of CELLS has {n:,} points, "
                             + ("a negative count" if n < 0 else
                                f"past the {size:,} numbers declared") + ": the file is damaged")
        position += 1 + n
    if position != size:
        raise ValueError(f"{path}: CELLS declares {size:,} numbers but its {cells:,} cells take "
                         f"{position:,}: the file is damaged")


def read_grid(path, progress=None, format=None, time=None, blocks=None):
    """Reads a mesh file into one vtkUnstructuredGrid: ``.vtu``, legacy ``.vtk``, ``.off``
    (vtkMERayOFFReader) and every format of meray.formats (Exodus II, CGNS, ``.pvtu``,
    ``.vtm``, gmsh, Abaqus, ...: by extension, or ``format``; ``time`` and ``blocks`` as
    there); raises ValueError with the reader's reason when it cannot. ``progress``: a
    meray.progress.Progress bar that the reader's progress events move. meray.formats.read
    also tells what was merged."""
    from . import formats

    return formats.read(path, format, time, blocks, progress).grid


def read_simple(path, kind, progress=None):
    """A ``.vtu``, legacy ``.vtk`` or ``.off`` file (``kind``) as a vtkUnstructuredGrid."""
    if kind == "vtu":
        _check_xml_declared_sizes(path)
        reader = vtkXMLUnstructuredGridReader()
        reader.SetFileName(path)
        _update(reader, progress, path)
        grid = reader.GetOutput()
    elif kind == "vtk":
        _check_legacy_cells(path)
        reader = vtkUnstructuredGridReader()
        reader.SetFileName(path)
        if not reader.IsFileUnstructuredGrid():
            raise ValueError(f"{path} is not a legacy VTK unstructured grid")
        _update(reader, progress, path)
        grid = reader.GetOutput()
    else:  # the thesis' / ZSweep's volume format
        from .merayFilters import vtkMERayOFFReader

        reader = vtkMERayOFFReader()
        reader.SetFileName(path)
        _update(reader, progress, path)
        if reader.GetLastErrorMessage():
            raise ValueError(reader.GetLastErrorMessage())
        grid = reader.GetOutput()
    if grid is None or grid.GetNumberOfCells() == 0:
        raise ValueError(f"{path}: no cells could be read")
    out = vtkUnstructuredGrid()
    out.ShallowCopy(grid)
    return out


def _grid(points, cells):
    """A vtkUnstructuredGrid of double ``points`` and ``cells`` [(VTK type, point ids), ...]."""
    from vtkmodules.vtkCommonCore import vtkPoints

    grid = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetDataTypeToDouble()
    for p in points:
        pts.InsertNextPoint(p)
    grid.SetPoints(pts)
    grid.Allocate(len(cells))
    for cell_type, ids in cells:
        grid.InsertNextCell(cell_type, len(ids), ids)
    return grid


def mixed_box(n=3, warp=0.3, seed=5):
    """A conforming mesh of every linear 3D cell over the box [0, 5] x [0, n] x [0, n]: slabs of
    n x n unit cubes along x, as hexahedra (x in [0, 2], interior points of the plane x = 1
    displaced by up to ``warp``: curved, non-planar quads), as 6 pyramids around each cube's
    centre ([2, 3]), as 2 wedges ([3, 4]), and as one pyramid (on x = 4) plus 10 tetrahedra
    ([4, 5], the other 5 pyramids split along their base's smallest-id diagonal). Point scalar
    ``s`` = x y + z, cell scalar ``region`` = the slab (0..3). The same construction as the C++
    tests' MixedBox, with numpy's seeded generator for the displacements."""
    import numpy as np
    from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkIntArray
    from vtkmodules.vtkCommonDataModel import (
        VTK_HEXAHEDRON, VTK_PYRAMID, VTK_TETRA, VTK_WEDGE)

    rng = np.random.default_rng(seed)
    points, scalars, lattice = [], [], {}

    def add(x, y, z):
        points.append((x, y, z))
        scalars.append(x * y + z)
        return len(points) - 1

    def lattice_point(i, j, k):
        if (i, j, k) not in lattice:
            x, y, z = float(i), float(j), float(k)
            if i == 1 and 0 < j < n and 0 < k < n:
                x, y, z = np.array([x, y, z]) + rng.uniform(-warp, warp, 3)
            lattice[(i, j, k)] = add(x, y, z)
        return lattice[(i, j, k)]

    hex_faces = [(0, 4, 7, 3), (1, 2, 6, 5), (0, 1, 5, 4), (3, 7, 6, 2), (0, 3, 2, 1), (4, 5, 6, 7)]
    cells, regions = [], []
    for j in range(n):
        for k in range(n):
            for i in range(5):
                v = [lattice_point(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))
                     for c in range(8)]
                h = [v[0], v[1], v[3], v[2], v[4], v[5], v[7], v[6]]
                region = 0 if i < 2 else i - 1
                if i < 2:
                    cells.append((VTK_HEXAHEDRON, h))
                    regions.append(region)
                    continue
                if i == 3:
                    cells += [(VTK_WEDGE, [h[0], h[1], h[2], h[4], h[5], h[6]]),
                              (VTK_WEDGE, [h[0], h[2], h[3], h[4], h[6], h[7]])]
                    regions += [region, region]
                    continue
                centre = add(i + 0.5, j + 0.5, k + 0.5)
                for f, face in enumerate(hex_faces):
                    q = [h[face[3]], h[face[2]], h[face[1]], h[face[0]]]
                    if i == 2 or f == 0:
                        cells.append((VTK_PYRAMID, q + [centre]))
                        regions.append(region)
                        continue
                    m = q.index(min(q))
                    a, b, c, d = q[m], q[(m + 1) % 4], q[(m + 2) % 4], q[(m + 3) % 4]
                    cells += [(VTK_TETRA, [a, b, c, centre]), (VTK_TETRA, [a, c, d, centre])]
                    regions += [region, region]
    grid = _grid(points, cells)
    s = vtkDoubleArray()
    s.SetName("s")
    for value in scalars:
        s.InsertNextValue(value)
    grid.GetPointData().SetScalars(s)
    r = vtkIntArray()
    r.SetName("region")
    for value in regions:
        r.InsertNextValue(value)
    grid.GetCellData().AddArray(r)
    return grid


def honeycomb(n=3, layers=2, warp=0.0, seed=3):
    """A conforming mesh of pentagonal and hexagonal prisms and wedges: n x n hexagons of a
    honeycomb (unit edges), every third one cut along a diagonal into a pentagon and a
    triangle, extruded in ``layers`` unit layers along z. Points of the inner layers move by up
    to ``warp`` along each axis (warped caps and sides, split by the smallest-id rule), and the
    point ids are shuffled (seeded), so the fans of the faces start anywhere. Point scalars
    ``s`` = x y + z and ``linear`` = x + 2 y + 3 z; cell scalar ``kind`` = the VTK cell type."""
    import numpy as np
    from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkIntArray
    from vtkmodules.vtkCommonDataModel import (
        VTK_HEXAGONAL_PRISM, VTK_PENTAGONAL_PRISM, VTK_WEDGE)

    rng = np.random.default_rng(seed)
    corners, index = [], {}

    def corner(x, y):
        key = (round(x, 6), round(y, 6))
        if key not in index:
            index[key] = len(corners)
            corners.append((x, y))
        return index[key]

    polygons = []
    for i in range(n):
        for j in range(n):
            cx, cy = 1.5 * i, np.sqrt(3.0) * (j + 0.5 * (i % 2))
            hexagon = [corner(cx + np.cos(a), cy + np.sin(a))
                       for a in np.arange(6) * np.pi / 3.0]  # counter-clockwise
            if (i + 2 * j) % 3 == 0:
                polygons += [hexagon[:5], [hexagon[4], hexagon[5], hexagon[0]]]
            else:
                polygons.append(hexagon)
    layer = len(corners)
    xyz = np.array([(x, y, float(k)) for k in range(layers + 1) for x, y in corners])
    inner = (xyz[:, 2] > 0) & (xyz[:, 2] < layers)
    xyz[inner] += rng.uniform(-warp, warp, (int(inner.sum()), 3))
    order = rng.permutation(len(xyz))  # new id of each point
    points = np.empty_like(xyz)
    points[order] = xyz
    kinds = {3: VTK_WEDGE, 5: VTK_PENTAGONAL_PRISM, 6: VTK_HEXAGONAL_PRISM}
    cells = [(kinds[len(polygon)], [int(order[k * layer + v]) for v in polygon] +
              [int(order[(k + 1) * layer + v]) for v in polygon])
             for k in range(layers) for polygon in polygons]
    grid = _grid(points, cells)
    kind = vtkIntArray()
    kind.SetName("kind")
    for cell_type, _ in cells:
        kind.InsertNextValue(cell_type)
    grid.GetCellData().AddArray(kind)
    for name, values in (("s", points[:, 0] * points[:, 1] + points[:, 2]),
                         ("linear", points[:, 0] + 2 * points[:, 1] + 3 * points[:, 2])):
        array = vtkDoubleArray()
        array.SetName(name)
        for value in values:
            array.InsertNextValue(float(value))
        grid.GetPointData().AddArray(array)
    grid.GetPointData().SetActiveScalars("s")
    return grid


def mixed_cells():
    """Data/mixed_cells.vtu: mixed_box(3, 0.3, 5) as saved by Data/make_mixed_cells.py."""
    return read_grid(os.path.join(data_dir(), "mixed_cells.vtu"))


# The box with cavities tetgen_holes() meshes: [0, 2] x [0, 1] x [0, 1] minus two cubes.
_HOLE_BOXES = [(0.3, 0.3, 0.3, 0.7, 0.7, 0.7), (1.2, 0.2, 0.4, 1.7, 0.6, 0.8)]


def _box_poly_lines(boxes, holes):
    """A TetGen .poly file: the outer box and cavity boxes as quad facets, one hole point each."""
    nodes, facets = [], []
    order = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    for x0, y0, z0, x1, y1, z1 in boxes:
        base = len(nodes)
        for c in range(8):
            nodes.append((x1 if c & 1 else x0, y1 if c & 2 else y0, z1 if c & 4 else z0))
        facets.extend(tuple(base + k for k in f) for f in order)
    lines = [f"{len(nodes)} 3 0 0"]
    lines += [f"{i} {x!r} {y!r} {z!r}" for i, (x, y, z) in enumerate(nodes)]
    lines.append(f"{len(facets)} 0")
    for f in facets:
        lines += ["1 0", "4 " + " ".join(map(str, f))]
    lines.append(str(len(holes)))
    lines += [f"{i} {x!r} {y!r} {z!r}" for i, (x, y, z) in enumerate(holes)]
    lines.append("0")
    return lines


def tetgen_holes(max_volume=2e-5, cache_dir=None):
    """A TetGen mesh of the box [0,2]x[0,1]x[0,1] with two cube cavities (rays leave and
    re-enter the mesh), point scalar ``f = x + y z``: ~2/max_volume tetrahedra (2e-5: ~150k).

    Runs the ``tetgen`` command-line tool with fixed switches (``-pq1.5a<max_volume>Q``; TetGen
    is deterministic for a given input) in ``cache_dir`` (default a temporary folder) and reads
    its .node/.ele output. Raises FileNotFoundError without the tool."""
    import shutil
    import subprocess
    import tempfile

    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import VTK_TETRA, vtkCellArray

    tool = shutil.which("tetgen")
    if not tool:
        raise FileNotFoundError("the tetgen command-line tool was not found (apt install tetgen)")
    if not max_volume > 0:
        raise ValueError("max_volume must be positive")
    holes = [((b[0] + b[3]) / 2, (b[1] + b[4]) / 2, (b[2] + b[5]) / 2) for b in _HOLE_BOXES]
    boxes = [(0.0, 0.0, 0.0, 2.0, 1.0, 1.0)] + _HOLE_BOXES
    folder = cache_dir or tempfile.mkdtemp(prefix="meray-tetgen-")
    os.makedirs(folder, exist_ok=True)
    # No dot in the stem: TetGen cuts its output names at the first one (holes_0.002.poly gave
    # holes_0.3.node).
    stem = os.path.join(folder, "holes_" + f"{max_volume:g}".replace(".", "p"))
    if not os.path.isfile(stem + ".1.ele"):
        with open(stem + ".poly", "w") as f:
            f.write("\n".join(_box_poly_lines(boxes, holes)) + "\n")
        subprocess.run([tool, f"-pq1.5a{max_volume:g}Q", stem + ".poly"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    node = np.loadtxt(stem + ".1.node", skiprows=1, comments="#", ndmin=2)
    ele = np.loadtxt(stem + ".1.ele", skiprows=1, comments="#", dtype=np.int64, ndmin=2)
    xyz = np.ascontiguousarray(node[:, 1:4])
    first = int(node[0, 0])  # .node numbering starts at 0 or 1
    tets = ele[:, 1:5] - first
    points = vtkPoints()
    points.SetData(numpy_to_vtk(xyz, deep=True))
    cells = vtkCellArray()
    offsets = np.arange(0, 4 * len(tets) + 1, 4, dtype=np.int64)
    cells.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True),
                  numpy_to_vtkIdTypeArray(np.ascontiguousarray(tets.reshape(-1)), deep=True))
    grid = vtkUnstructuredGrid()
    grid.SetPoints(points)
    grid.SetCells(VTK_TETRA, cells)
    scalars = numpy_to_vtk(np.ascontiguousarray(xyz[:, 0] + xyz[:, 1] * xyz[:, 2]), deep=True)
    scalars.SetName("f")
    grid.GetPointData().SetScalars(scalars)
    if cache_dir is None:
        shutil.rmtree(folder, ignore_errors=True)
    return grid
