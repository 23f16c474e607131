"""Cells built and rendered the way several test files need them: meray's render of a grid
with path lengths (the prism, polyhedron, Lagrange and external-mesh tests), grids of given
cells and polyhedra, quadratic cells elevated from linear ones (the quadratic tests and the
ParaView plugin's), and the mapper's warnings caught. Here so that no test file imports
another.
"""

import numpy as np

import meray
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand, vtkDoubleArray, vtkIdList, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

SIZE = 160
POLYHEDRON = 42


def use_scalars(mapper, grid, cell_array=None):
    """Points `mapper` at the cell array `cell_array`, or at the grid's active point scalars
    (None): returns their range."""
    if cell_array:
        mapper.SetScalarModeToUseCellFieldData()
        mapper.SelectScalarArray(cell_array)
        return grid.GetCellData().GetArray(cell_array).GetRange()
    return grid.GetPointData().GetScalars().GetRange()


def render(grid, camera, mode="EME", interpolation="faces", scalars="s"):
    m = meray.vtkMERayVolumeMapper()
    m.SetInputData(grid)
    grid.GetPointData().SetActiveScalars(scalars)
    m.SetMode(m.ME if mode == "ME" else m.EME)
    if interpolation == "native":
        m.SetCellInterpolationToNative()
    m.SetMaximumOpacity(1.0)  # the path length is the whole chord
    m.SetCountMissingRays(1)
    lo, hi = grid.GetPointData().GetScalars().GetRange()
    prop = meray.transfer_property([(lo, (1, 0.5, 0.2)), (hi, (0.2, 0.5, 1))],
                                   [(lo, 0.2), (hi, 1.0)], 0.5)
    image, length = meray.render_array(m, meray.make_volume(m, prop), camera, SIZE, SIZE,
                                       path_length=True)
    assert m.GetLastErrorMessage() == "", m.GetLastErrorMessage()
    return m, image, length


def face_stream(faces):
    stream = vtkIdList()
    stream.InsertNextId(len(faces))
    for face in faces:
        stream.InsertNextId(len(face))
        for p in face:
            stream.InsertNextId(p)
    return stream


def grid_of(points, cells, scalar=lambda p: p[0] + 2 * p[1] + 3 * p[2]):
    """A grid of ``points`` and ``cells`` [(type, ids or faces), ...], scalar ``s``."""
    g = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetDataTypeToDouble()
    s = vtkDoubleArray()
    s.SetName("s")
    for p in points:
        pts.InsertNextPoint(p)
        s.InsertNextValue(scalar(p))
    g.SetPoints(pts)
    g.GetPointData().SetScalars(s)
    for kind, ids in cells:
        if kind == POLYHEDRON:
            g.InsertNextCell(kind, face_stream(ids))
        else:
            g.InsertNextCell(kind, len(ids), ids)
    return g


TET_EDGES = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]
HEX_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5),
             (2, 6), (3, 7)]
HEX_FACES = [(0, 3, 7, 4), (1, 2, 6, 5), (0, 1, 5, 4), (3, 2, 6, 7), (0, 1, 2, 3), (4, 5, 6, 7)]
WEDGE_EDGES = [(0, 1), (1, 2), (2, 0), (3, 4), (4, 5), (5, 3), (0, 3), (1, 4), (2, 5)]
WEDGE_QUADS = [(0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5)]
PYRAMID_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (0, 4), (1, 4), (2, 4), (3, 4)]

# VTK type: (the linear type it is made from, its extra nodes as the corners they average).
QUADRATIC = {
    24: (10, TET_EDGES),
    25: (12, HEX_EDGES),
    29: (12, HEX_EDGES + HEX_FACES + [tuple(range(8))]),
    26: (13, WEDGE_EDGES),
    31: (13, WEDGE_EDGES[:6]),
    32: (13, WEDGE_EDGES + WEDGE_QUADS),
    27: (14, PYRAMID_EDGES),
}


def elevate(linear, choose, array=None):
    """``linear`` with every cell of a type in ``choose`` ({linear type: quadratic type}) made
    quadratic: extra nodes at the mean of the corners they stand for (shared between cells),
    point scalars (the active ones, or the point array named ``array``) there the mean of the
    corners' (the field stays linear on every edge)."""
    xyz = vtk_to_numpy(linear.GetPoints().GetData()).astype(np.float64)
    source = linear.GetPointData().GetArray(array) if array else linear.GetPointData().GetScalars()
    values = vtk_to_numpy(source).astype(np.float64)
    points, scalars, made = list(xyz), list(values), {}
    out = vtkUnstructuredGrid()
    for c in range(linear.GetNumberOfCells()):
        corner = [int(v) for v in _cell_points(linear, c)]
        kind = linear.GetCellType(c)
        if kind not in choose:
            out.InsertNextCell(kind, len(corner), corner)
            continue
        quadratic = choose[kind]
        nodes = list(corner)
        for group in QUADRATIC[quadratic][1]:
            key = tuple(sorted(corner[k] for k in group))
            if key not in made:
                made[key] = len(points)
                points.append(xyz[list(key)].mean(axis=0))
                scalars.append(values[list(key)].mean())
            nodes.append(made[key])
        out.InsertNextCell(quadratic, len(nodes), nodes)
    vp = vtkPoints()
    vp.SetDataTypeToDouble()
    vp.SetData(numpy_to_vtk(np.array(points), deep=True))
    out.SetPoints(vp)
    scalars = numpy_to_vtk(np.array(scalars), deep=True)
    scalars.SetName(array or "s")
    out.GetPointData().SetScalars(scalars)
    for k in range(linear.GetCellData().GetNumberOfArrays()):
        out.GetCellData().AddArray(linear.GetCellData().GetArray(k))
    return out


def _cell_points(grid, c):
    from vtkmodules.vtkCommonCore import vtkIdList

    ids = vtkIdList()
    grid.GetCellPoints(c, ids)
    return [ids.GetId(k) for k in range(ids.GetNumberOfIds())]


class Warnings:
    def __init__(self, mapper):
        self.messages = []

        @calldata_type(VTK_STRING)
        def on_warning(obj, event, text):
            self.messages.append(text)

        mapper.AddObserver(vtkCommand.WarningEvent, on_warning)
