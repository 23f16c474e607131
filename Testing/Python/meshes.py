"""Meshes made for tests where cells must straddle planes: coarse, irregular, with cavities.

Shared by the VTK module's tests and the ParaView plugin's (which import it from here, like
xscreen.py). Each is a pure function of its arguments (seeded), so that every process and every
run gets the same cells.
"""
import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkIdList, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPolyData
from vtkmodules.vtkFiltersCore import vtkAppendFilter, vtkDelaunay3D

from meray.vtkcompat import extract_cells


def _scalar(xyz, radius):
    return np.sin(0.6 * xyz[:, 0]) + np.cos(0.5 * xyz[:, 1]) * xyz[:, 2] / radius


def delaunay_grid(points=400, seed=7, radius=6.0):
    """A coarse Delaunay tetrahedralisation of random points in a ball: large irregular cells
    that straddle any cut plane, with a smooth point scalar "s"."""
    rng = np.random.default_rng(seed)
    xyz = rng.normal(size=(points, 3))
    xyz *= (radius * rng.random(points) ** (1 / 3) / np.linalg.norm(xyz, axis=1))[:, None]
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(xyz, deep=True))
    cloud = vtkPolyData()
    cloud.SetPoints(pts)
    tets = vtkDelaunay3D()
    tets.SetInputData(cloud)
    tets.Update()
    grid = tets.GetOutput()
    values = numpy_to_vtk(_scalar(xyz, radius), deep=True)
    values.SetName("s")
    grid.GetPointData().SetScalars(values)
    return grid


def hollow_grid(points=600, seed=11, radius=6.0, hole=2.8):
    """The Delaunay ball without the cells whose centroid lies within `hole` of the centre, nor
    those in a slot along x: non-convex, with a cavity that rays leave and re-enter."""
    grid = delaunay_grid(points, seed, radius)
    xyz = vtk_to_numpy(grid.GetPoints().GetData())
    cells = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
    centre = xyz[cells].mean(axis=1)
    slot = (np.abs(centre[:, 1]) < 1.0) & (centre[:, 2] > 1.5)
    keep = np.nonzero((np.linalg.norm(centre, axis=1) > hole) & ~slot)[0]
    ids = vtkIdList()
    for c in keep.tolist():
        ids.InsertNextId(c)
    extract = extract_cells()
    extract.SetInputData(grid)
    extract.SetCellList(ids)
    extract.Update()
    return extract.GetOutput()


def warped_hexahedra(cells=6, seed=3, size=10.0, warp=0.3):
    """cells^3 hexahedra over a cube of side `size`, interior points moved at random by up to
    `warp` of a cell: no cut plane follows their faces. Point scalar "s"."""
    image = vtkImageData()
    image.SetDimensions(cells + 1, cells + 1, cells + 1)
    h = size / cells
    image.SetOrigin(-size / 2, -size / 2, -size / 2)
    image.SetSpacing(h, h, h)
    append = vtkAppendFilter()  # voxels become hexahedra
    append.AddInputData(image)
    append.MergePointsOn()
    append.Update()
    grid = append.GetOutput()
    xyz = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64)
    interior = np.all(np.abs(xyz) < size / 2 - 1e-9, axis=1)
    rng = np.random.default_rng(seed)
    xyz[interior] += rng.uniform(-warp * h, warp * h, size=(int(interior.sum()), 3))
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(xyz, deep=True))
    grid.SetPoints(pts)
    values = numpy_to_vtk(_scalar(xyz, size / 2), deep=True)
    values.SetName("s")
    grid.GetPointData().SetScalars(values)
    return grid
