"""Mesh files as one vtkUnstructuredGrid, through the libraries made for them: VTK's own readers
(Exodus II, CGNS, multi-block and parallel XML, Fluent, OpenFOAM, Tecplot, AVS UCD, EnSight)
and meshio (gmsh, Abaqus, Nastran, MED, Medit, ...). Blocks, pieces and zones are merged into
one grid, coincident points joined, with the arrays all of them have; what was merged, the time
step and the arrays are told in the returned notes.
"""

import os
import re

# name: (extensions, description); the order is the order of detection by extension.
VTK_FORMATS = {
    "vtu": ((".vtu",), "VTK XML unstructured grid"),
    "vtk": ((".vtk",), "VTK legacy file"),
    "off": ((".off",), "the thesis' volume file"),
    "pvtu": ((".pvtu",), "VTK parallel XML unstructured grid (pieces)"),
    "vtm": ((".vtm", ".vtmb"), "VTK XML multi-block data set"),
    "exodus": ((".e", ".exo", ".ex2", ".exii", ".g", ".gen"), "Exodus II"),
    "cgns": ((".cgns",), "CGNS"),
    "fluent": ((".cas",), "ANSYS Fluent case"),
    "openfoam": ((".foam",), "OpenFOAM case (or its folder, or its controlDict)"),
    "tecplot": ((".dat", ".tec"), "Tecplot ASCII"),
    "avsucd": ((), "AVS UCD (.inp: give --format avsucd; .inp is read as Abaqus)"),
    "ensight": ((".case",), "EnSight Gold case"),
}
# meshio's names for the volume formats it reads, by extension (meshio decides the rest).
MESHIO_FORMATS = {
    "gmsh": ((".msh",), "gmsh"),
    "abaqus": ((".inp",), "Abaqus"),
    "nastran": ((".bdf", ".nas", ".fem"), "Nastran"),
    "med": ((".med",), "Salome MED"),
    "medit": ((".mesh", ".meshb"), "Medit"),
    "netgen": ((".vol",), "Netgen"),
    "su2": ((".su2",), "SU2"),
    "xdmf": ((".xdmf", ".xmf"), "XDMF"),
    "ugrid": ((".ugrid",), "AFLR UGRID"),
    "permas": ((".post", ".dato"), "PERMAS"),
    "flac3d": ((".f3grid",), "FLAC3D"),
    "tetgen": ((".ele",), "TetGen (.node and .ele)"),
    "ansys": ((), "ANSYS msh (give --format ansys; .msh is read as gmsh)"),
}


def formats():
    """Every format name with its extensions and description, VTK's first."""
    return {**VTK_FORMATS, **MESHIO_FORMATS}


def detect(path, format=None):
    """The format of ``path``: ``format`` when given (ValueError if unknown), else by its
    extension, or "openfoam" for a folder holding system/controlDict or a controlDict."""
    known = formats()
    if format:
        if format not in known:
            raise ValueError(f"unknown format '{format}'; known: {', '.join(known)}")
        return format
    if os.path.isdir(path):
        if os.path.isfile(os.path.join(path, "system", "controlDict")):
            return "openfoam"
        raise ValueError(f"{path}: is a directory, and not an OpenFOAM case (no system/controlDict)")
    if os.path.basename(path) == "controlDict":
        return "openfoam"
    lower = path.lower()
    if re.search(r"\.e-s\.\d+$", lower) or re.search(r"\.(e|exo|ex2)\.\d+\.\d+$", lower):
        return "exodus"  # time-split or decomposed Exodus files
    for name, (extensions, _) in known.items():
        if lower.endswith(extensions):
            return name
    listed = ", ".join(e for exts, _ in known.values() for e in exts)
    raise ValueError(f"{path}: unknown file type (known extensions: {listed}; or give --format)")


class Read:
    """The result of reading: ``grid`` (vtkUnstructuredGrid) and ``notes`` (lines saying what
    was merged, which time step, which arrays)."""

    def __init__(self, grid, notes):
        self.grid = grid
        self.notes = notes


def read(path, format=None, time=None, blocks=None, progress=None):
    """Reads ``path`` into one vtkUnstructuredGrid. ``time``: the time step (index from 0) of a
    file with several (Exodus, CGNS, OpenFOAM, EnSight, VTM series: default the first);
    ``blocks``: names or indices of the blocks to keep (default all). ValueError with the
    reader's reason when it cannot."""
    from . import data

    if not os.path.lexists(path):
        data.check_file(path)  # "no such file" (or a broken link) before any format question
    name = detect(path, format)
    if name == "openfoam" and os.path.isdir(path):
        path = os.path.join(path, "system", "controlDict")
    data.check_file(path, f"a {formats()[name][1]} file")
    if name in MESHIO_FORMATS or name in ("vtu", "vtk", "off"):
        if time not in (None, 0):
            raise ValueError(f"{path}: --time {time}: a {formats()[name][1]} file has one time step")
    if name in MESHIO_FORMATS:
        return _read_meshio(path, name, blocks)
    if name in ("vtu", "vtk", "off"):
        if blocks:
            raise ValueError(f"{path}: --block: a {formats()[name][1]} file is one block")
        grid = data.read_simple(path, name, progress)
        return Read(grid, [])
    try:
        # The CGNS library prints its own errors on stderr: kept, and said in the error.
        with _stderr_kept(name == "cgns") as printed:
            reader, times = _vtk_reader(name, path)
            step = _choose_time(reader, name, times, time, path)
            data._update(reader, progress, path)
    except ValueError as e:
        if name == "cgns":
            return _cgns_through_meshio(path, blocks, f"{e}{printed.text}")
        raise
    output = reader.GetOutputDataObject(0)
    grid, notes = merge(output, blocks, path, skip_surfaces=name in ("openfoam", "fluent", "ensight"),
                        pieces=name == "pvtu", cell_zones_only=name == "fluent")
    if step is not None:
        notes.insert(0, step)
    return Read(grid, notes)


class _stderr_kept:
    """Within it, what a C library writes to file descriptor 2 goes to a file instead, kept as
    ``text`` (" (the library: ...)"), when ``active``."""

    def __init__(self, active):
        self.active = active
        self.text = ""

    def __enter__(self):
        if self.active:
            import sys
            import tempfile

            sys.stderr.flush()
            self.file = tempfile.TemporaryFile()
            self.saved = os.dup(2)
            os.dup2(self.file.fileno(), 2)
        return self

    def __exit__(self, *exc):
        if self.active:
            os.dup2(self.saved, 2)
            os.close(self.saved)
            self.file.seek(0)
            printed = " ".join(self.file.read().decode("utf-8", "replace").split())
            self.file.close()
            self.text = f" (the library: {printed})" if printed else ""
        return False


# name: (VTK module, reader class, the methods that switch on every block and array, called
# once the reader has read the file's information).
_VTK_READERS = {
    "pvtu": ("vtkIOXML", "vtkXMLPUnstructuredGridReader", ()),
    "vtm": ("vtkIOXML", "vtkXMLMultiBlockDataReader", ()),
    "exodus": ("vtkIOExodus", "vtkExodusIIReader", ("GenerateGlobalNodeIdArrayOn",)),
    "cgns": ("vtkIOCGNSReader", "vtkCGNSReader",
             ("EnableAllBases", "EnableAllPointArrays", "EnableAllCellArrays")),
    "fluent": ("vtkIOGeometry", "vtkFLUENTReader", ()),
    # Polyhedra as they are: meray splits them exactly (VTK's decomposition is not); VTK >= 9.3
    # has no decomposition left to switch off ("?": where the reader has the method).
    "openfoam": ("vtkIOGeometry", "vtkOpenFOAMReader",
                 ("EnableAllCellArrays", "EnableAllPointArrays", "CreateCellToPointOn",
                  "?DecomposePolyhedraOff")),
    "tecplot": ("vtkIOGeometry", "vtkTecplotReader", ()),
    "avsucd": ("vtkIOGeometry", "vtkAVSucdReader", ("EnableAllPointArrays", "EnableAllCellArrays")),
    "ensight": ("vtkIOEnSight", "vtkGenericEnSightReader", ()),
}


def _vtk_reader(name, path):
    """The VTK reader for ``name`` set up to read everything (all blocks, all arrays), and the
    time values it offers."""
    import importlib

    if name not in _VTK_READERS:
        raise ValueError(f"{path}: no reader for format '{name}'")
    module, cls, switches = _VTK_READERS[name]
    reader = getattr(importlib.import_module(f"vtkmodules.{module}"), cls)()
    (reader.SetCaseFileName if name == "ensight" else reader.SetFileName)(path)
    _information(reader, path)
    for switch in switches:
        if not switch.startswith("?") or hasattr(reader, switch[1:]):
            getattr(reader, switch.lstrip("?"))()
    if name == "exodus":
        for kind in (reader.NODAL, reader.ELEM_BLOCK):  # nodal and element variables
            reader.SetAllArrayStatus(kind, 1)
        return reader, []  # its time steps are numbered (SetTimeStep): see _choose_time
    return reader, _pipeline_times(reader)


def _information(reader, path):
    """reader.UpdateInformation(), with what the reader reports (a file it cannot parse) raised."""
    from . import data

    messages = data._ReaderMessages(reader)
    try:
        reader.UpdateInformation()
    finally:
        messages.close()
    errors = [m for m in messages.messages if "returned failure" not in m]
    if errors or messages.messages:
        text = re.sub(r"^.*?\(0x[0-9a-fA-F]+\):\s*", "", (errors or messages.messages)[0])
        raise ValueError(f"{path}: the reader reported: {text}")


def _pipeline_times(reader):
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp

    info = reader.GetOutputInformation(0)
    return list(info.Get(sddp.TIME_STEPS()) or []) if info.Has(sddp.TIME_STEPS()) else []


def _choose_time(reader, name, times, time, path):
    """Sets the time step to read; the note that says which, or None for a file of one."""
    if not times:
        if name == "exodus" and reader.GetNumberOfTimeSteps() > 0:
            times = list(range(reader.GetNumberOfTimeSteps()))
        elif time not in (None, 0):
            raise ValueError(f"{path}: --time {time}: the file has no time steps")
        else:
            return None
    step = 0 if time is None else int(time)
    if not 0 <= step < len(times):
        raise ValueError(f"{path}: --time {time}: the file has {len(times)} time steps "
                         f"(0 to {len(times) - 1})")
    if name == "exodus":
        reader.SetTimeStep(step)
    else:
        from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp

        reader.GetOutputInformation(0).Set(sddp.UPDATE_TIME_STEP(), times[step])
    if len(times) == 1:
        return None
    return (f"time step {step} of {len(times)}"
            + (f" (t = {times[step]:g})" if name != "exodus" else "") + "; --time chooses another")


def leaves(data_object):
    """(name, vtkDataSet) of every leaf of a composite data set (multi-block, partitioned: the
    object itself if it is a data set), named by the block's NAME where it has one, else by its
    flat index."""
    from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet, vtkDataSet

    if data_object is None:
        return []
    if isinstance(data_object, vtkDataSet):
        return [("0", data_object)]
    out = []
    iterator = data_object.NewIterator()
    iterator.SkipEmptyNodesOn()
    iterator.InitTraversal()
    while not iterator.IsDoneWithTraversal():
        leaf = iterator.GetCurrentDataObject()
        if isinstance(leaf, vtkDataSet):
            name = str(len(out))  # unnamed: its index among the leaves, as --block counts
            if iterator.HasCurrentMetaData():
                meta = iterator.GetCurrentMetaData()
                if meta.Has(vtkCompositeDataSet.NAME()):
                    name = meta.Get(vtkCompositeDataSet.NAME())
            out.append((name, leaf))
        iterator.GoToNextItem()
    return out


def _has_3d_cells(dataset):
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

    from . import merayFilters

    dim = merayFilters.vtkMERayVolumeMapper.GetCellTypeDimension
    if dataset.GetNumberOfCells() == 0:
        return False
    if isinstance(dataset, vtkUnstructuredGrid):
        import numpy as np

        from .vtkcompat import cell_types

        return any(dim(int(t)) == 3 for t in np.unique(cell_types(dataset)))
    return dataset.GetMaxCellSize() >= 4 and dataset.GetCell(0).GetCellDimension() == 3


def _select(named, blocks, path):
    if not blocks:
        return named
    chosen = []
    for wanted in blocks:
        # A block's name first; else its index among the blocks: one block either way.
        match = [(n, d) for n, d in named if n == wanted]
        if not match and wanted.isdigit() and int(wanted) < len(named):
            match = [named[int(wanted)]]
        if not match:
            raise ValueError(f"{path}: --block {wanted}: no such block (blocks: "
                             + ", ".join(f"#{i} '{n}'" for i, (n, _) in enumerate(named)) + ")")
        chosen += [m for m in match[:1] if m not in chosen]
    return chosen


# Fluent's cell zone types; its other zones are faces (VTK >= 9.3 names its blocks "name:type"
# and gives face zones as blocks of the cells beside them, which would double the volume).
_FLUENT_CELL_ZONES = ("fluid", "solid")


def merge(data_object, blocks=None, path="", skip_surfaces=False, pieces=False,
          cell_zones_only=False):
    """One vtkUnstructuredGrid of the leaves of ``data_object`` (chosen by ``blocks``), their
    coincident points joined (also within one leaf that is a reader's appended ``pieces``);
    ``cell_zones_only``: a Fluent case's cell zones alone; (grid, notes)."""
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

    named = [(n, d) for n, d in leaves(data_object) if d.GetNumberOfCells() > 0]
    notes = []
    if cell_zones_only:
        faces = [n for n, _ in named if ":" in n and n.rsplit(":", 1)[1] not in _FLUENT_CELL_ZONES]
        if faces:
            notes.append(f"left out {len(faces)} face zones: " + ", ".join(faces))
        named = [(n, d) for n, d in named if n not in faces]
    named = _select(named, blocks, path)
    if skip_surfaces:
        volume = [(n, d) for n, d in named if _has_3d_cells(d)]
        if len(volume) < len(named):
            notes.append(f"left out {len(named) - len(volume)} blocks without 3D cells "
                         "(boundary patches)")
        named = volume
    if not named:
        raise ValueError(f"{path}: no cells could be read")
    if len(named) == 1 and isinstance(named[0][1], vtkUnstructuredGrid) and not pieces and \
            named[0][1].GetPointData().GetArray(_NODE_NUMBERS) is None:
        grid = vtkUnstructuredGrid()
        grid.ShallowCopy(named[0][1])
        return grid, notes
    from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet

    from .merayFilters import vtkMERayMergeBlocks

    blocks_in = vtkMultiBlockDataSet()
    for i, (_, d) in enumerate(named):
        blocks_in.SetBlock(i, d)
    join = vtkMERayMergeBlocks()
    join.SetNodeNumberArray(_NODE_NUMBERS)  # blocks and pieces share their interface points
    join.SetInputData(blocks_in)
    join.Update()
    grid = vtkUnstructuredGrid()
    grid.ShallowCopy(join.GetOutput())
    for name in _READER_NUMBERS:
        grid.GetPointData().RemoveArray(name)
    if pieces:
        notes.append(f"pieces merged: {join.GetNumberOfJoinedPoints():,} points they shared "
                     f"joined, {grid.GetNumberOfPoints():,} points")
    if len(named) > 1:
        listed = ", ".join(f"{n} ({d.GetNumberOfCells():,} cells)" for n, d in named[:8])
        notes.append(f"merged {len(named)} blocks: {listed}" + (", ..." if len(named) > 8 else "")
                     + f"; {grid.GetNumberOfPoints():,} points after joining shared ones")
        dropped = _arrays_not_everywhere(named)
        if dropped:
            notes.append("arrays not in every block, left out: " + ", ".join(dropped))
    return grid, notes


# Point arrays the Exodus reader makes (not the file's fields): its node numbers join blocks.
_NODE_NUMBERS = "GlobalNodeId"
_READER_NUMBERS = (_NODE_NUMBERS, "PedigreeNodeId")


def _arrays_not_everywhere(named):
    kinds = []
    for attr, label in (("GetPointData", "point"), ("GetCellData", "cell")):
        sets = [{getattr(d, attr)().GetArrayName(i) for i in range(getattr(d, attr)().GetNumberOfArrays())}
                for _, d in named]
        everywhere = set.intersection(*sets) if sets else set()
        kinds += [f"{n} ({label})" for n in sorted(set.union(*sets) - everywhere) if n]
    return kinds


def _cgns_through_meshio(path, blocks, vtk_error):
    """A CGNS file VTK's reader refused (meshio writes a minimal layout VTK does not parse):
    meshio's reader, or both reasons."""
    try:
        result = _read_meshio(path, "cgns", blocks)
    except ValueError as e:
        raise ValueError(f"{vtk_error}; meshio: {e}") from None
    result.notes.insert(0, "read by meshio: VTK's CGNS reader refused the file")
    return result


# gmsh's 18-node prism in VTK's node order (VTK_BIQUADRATIC_QUADRATIC_WEDGE): its mid-edge
# nodes as meshio reorders a 15-node prism, then its quad faces' centres (gmsh: faces 0-1-4-3,
# 0-2-5-3, 1-2-5-4; VTK: 0-1-4-3, 1-2-5-4, 2-0-3-5). meshio 5.0 passes gmsh's order through,
# which tangles every such cell (gmsh -order 2 writes them for extruded meshes).
_GMSH_WEDGE18 = [0, 1, 2, 3, 4, 5, 6, 9, 7, 12, 14, 13, 8, 10, 11, 15, 17, 16]


def _meshio_order_fix(name, cell_type):
    """The permutation to VTK's node order of a meshio cell block of ``cell_type`` read from a
    file of format ``name``, where this meshio leaves it in the file's order; else None."""
    if name != "gmsh" or cell_type != "wedge18":
        return None
    import numpy as np
    from meshio.gmsh import common

    probe = common._gmsh_to_meshio_order("wedge18", np.arange(18)[None, :])[0]
    return _GMSH_WEDGE18 if list(probe) == list(range(18)) else None


def _read_meshio(path, name, blocks):
    """A file meshio reads, as a vtkUnstructuredGrid with its point and cell arrays."""
    import numpy as np

    try:
        import meshio
        from meshio._vtk_common import meshio_to_vtk_type
    except ImportError:
        raise ValueError(f"{path}: reading {name} files needs meshio (Debian python3-meshio; "
                         "scripts/setup.sh installs it)") from None
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.util.vtkConstants import VTK_UNSIGNED_CHAR
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkUnstructuredGrid

    try:
        mesh = meshio.read(path, file_format=name if name != "cgns" else "cgns")
    except Exception as e:  # meshio raises its own ReadError, and anything a parser meets
        text = " ".join(str(e).split()) or type(e).__name__
        raise ValueError(f"{path}: meshio could not read it as {name}: {text}") from None
    named = [(f"{i}:{b.type}", (i, b)) for i, b in enumerate(mesh.cells)]
    chosen = _select(named, blocks, path)
    types, connectivity, sizes = [], [], []
    for _, (_, block) in chosen:
        vtk_type = meshio_to_vtk_type.get(block.type)
        if vtk_type is None:
            raise ValueError(f"{path}: meshio cell type '{block.type}' has no VTK cell type")
        data = np.asarray(block.data, dtype=np.int64)
        fix = _meshio_order_fix(name, block.type)
        if fix is not None:
            data = data[:, fix]
        types.append(np.full(len(data), vtk_type, dtype=np.uint8))
        connectivity.append(data.ravel())
        sizes.append(np.full(len(data), data.shape[1], dtype=np.int64))
    if not types:
        raise ValueError(f"{path}: no cells could be read")
    offsets = np.concatenate([[0], np.cumsum(np.concatenate(sizes))]).astype(np.int64)
    cells = vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True),
                  numpy_to_vtkIdTypeArray(np.concatenate(connectivity), deep=True))
    grid = vtkUnstructuredGrid()
    points = vtkPoints()
    xyz = np.asarray(mesh.points, dtype=np.float64)
    if xyz.shape[1] == 2:
        xyz = np.column_stack([xyz, np.zeros(len(xyz))])
    points.SetData(numpy_to_vtk(xyz, deep=True))
    grid.SetPoints(points)
    grid.SetCells(numpy_to_vtk(np.concatenate(types), deep=True, array_type=VTK_UNSIGNED_CHAR),
                  cells)
    for key, values in mesh.point_data.items():
        if key.startswith(f"{name}:"):
            continue  # meshio's own bookkeeping (gmsh:dim_tags, ...)
        values = np.asarray(values)
        if values.dtype.kind in "fiu" and len(values) == len(xyz):
            array = numpy_to_vtk(np.ascontiguousarray(values, dtype=np.float64), deep=True)
            array.SetName(key)
            grid.GetPointData().AddArray(array)
    for key, per_block in mesh.cell_data.items():
        if key.startswith(f"{name}:"):
            continue
        parts = [np.asarray(per_block[i]) for _, (i, _) in chosen]
        if all(p.dtype.kind in "fiu" for p in parts) and \
                len({p.shape[1:] for p in parts}) == 1:
            array = numpy_to_vtk(np.ascontiguousarray(np.concatenate(parts), dtype=np.float64),
                                 deep=True)
            array.SetName(key)
            grid.GetCellData().AddArray(array)
    if grid.GetPointData().GetNumberOfArrays():
        grid.GetPointData().SetActiveScalars(grid.GetPointData().GetArrayName(0))
    notes = [f"read by meshio as {name}"]
    if len(chosen) > 1:
        notes.append(f"merged {len(chosen)} cell blocks: "
                     + ", ".join(f"{n} ({len(b.data):,})" for n, (_, b) in chosen))
    return Read(grid, notes)
