"""A pvbatch script (run by scripts/paraview_seams.py through bin/meray pvbatch, serial or with
--np N) that renders one scene as Volume with each of the given mappers in turn and writes, for
each, PREFIX-<mapper>.png, and PREFIX.json: the ranks, the k-d tree boxes ParaView composited
the ranks' images by, the camera, the transfer functions' range and each mapper's render time.

  bin/meray pvbatch [--np N] scripts/paraview_seams_scene.py --scene worst --out PREFIX
      [--mappers ME-Ray "Projected tetra" ...] [--size 400 400]

Scenes (no files but Data/; the whole mesh on the first rank, as a reader gives it: the
Wavelet grids and the chamber are made here and read back from PREFIX-mesh.vtu):
  worst  the Wavelet 0..5 per axis (5 x 5 x 5 voxels) turned 20 degrees about z, split into
         625 tets as Tetrahedralize does: an axis-aligned grid puts every k-d tree cut within
         1/100 of a grid plane (the cut is a bin edge of a point histogram next to a plane of
         points), so no cell crosses a cut; turned, every cut crosses the big cells. Parallel
         projection along -z: every cut of 2, 3 and 4 ranks (x first, then y in each half)
         contains the view direction, so each seam is a line in the image.
  limb   Data/limb_ugrid.vtk (58,977 tets, non-convex), cell array chem_0 averaged to the
         points, perspective and oblique.
  hex    the same turned Wavelet grid as 125 hexahedra with the worst case's camera: what the
         Volume representation does with hexahedra (it splits them into tets itself).
  comb   the NASA combustion chamber (Data/combxyz.bin + combq.bin, PLOT3D, 43,008
         curvilinear hexahedra), Density, perspective and oblique.
"""
import argparse
import collections
import hashlib
import json
import math
import os
import sys
import time

from paraview import servermanager
from vtkmodules.util import numpy_support
from paraview.simple import (
    CellDatatoPointData,
    ColorBy,
    LegacyVTKReader,
    Render,
    SaveScreenshot,
    Show,
    XMLUnstructuredGridReader,
    _DisableFirstRenderCameraReset,
)

# The view and ramps Plugin/Testing/Python/seam_scene.py sets up too.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "Testing",
                                "Support"))
from pvscene import comparison_view, fixed_ramps  # noqa: E402

DATA = os.environ.get("MERAY_DATA") or os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "Data")
SCENES = ("worst", "limb", "hex", "comb")
# ScalarOpacityUnitDistance as a fraction of the longest side of the mesh: the opacity ramp
# ends at 1, so this sets how opaque the thickest part gets. The coarse grids are made nearly
# opaque at their centre (errors at a seam grow with the opacity behind it); the chamber's
# Density spans a narrow range and needs a short distance to be seen at all.
UNIT_DISTANCE = {"worst": 0.1, "hex": 0.1, "limb": 0.25, "comb": 0.05}
# The oblique cameras' distance as a fraction of the one that fits the bounding sphere: the
# meshes fill far less than their bounding sphere.
ZOOM = {"limb": 0.7, "comb": 0.75}

parser = argparse.ArgumentParser()
parser.add_argument("--scene", choices=SCENES, required=True)
parser.add_argument("--out", required=True, help="output prefix: PREFIX-<mapper>.png, PREFIX.json")
parser.add_argument("--mappers", nargs="+", default=["ME-Ray"])
parser.add_argument("--size", type=int, nargs=2, default=[400, 400])
parser.add_argument("--unit-distance", type=float,
                    help="ScalarOpacityUnitDistance as a fraction of the mesh's longest side "
                    "(default: the scene's)")
args = parser.parse_args()


def write_mesh(name, path):
    """The scene's whole mesh, made here with ParaView's VTK, written to `path` (.vtu).

    Read back by a reader, the mesh sits on the first rank only, identical for any number of
    ranks. A source that makes its pieces in parallel (Wavelet, PLOT3DReader) gives each rank a
    part with its own point numbering, and what is split into tetrahedra then depends on the
    number of ranks (Tetrahedralize picks each voxel's split by the parity of its local indices,
    the Volume representation's triangulator orders a hexahedron's points by local point id):
    500 of the worst case's tets were not in the serial mesh at 2 ranks. A ProgrammableSource on
    the first piece would do too, but it runs its script in this script's globals (pvbatch's
    built-in session) and leaves numpy's max, min, array, ... there."""
    from vtkmodules.vtkCommonTransforms import vtkTransform
    from vtkmodules.vtkFiltersCore import vtkAppendFilter
    from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter, vtkTransformFilter
    from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
    from vtkmodules.vtkIOParallel import vtkMultiBlockPLOT3DReader
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    if name == "comb":
        reader = vtkMultiBlockPLOT3DReader()
        reader.SetController(None)  # this rank reads the whole file, alone
        reader.AutoDetectFormatOn()
        reader.SetXYZFileName(os.path.join(DATA, "combxyz.bin"))
        reader.SetQFileName(os.path.join(DATA, "combq.bin"))
        reader.SetScalarFunctionNumber(100)  # Density
        reader.Update()
        block = reader.GetOutput().GetBlock(0)
    else:
        wavelet = vtkRTAnalyticSource()
        wavelet.SetWholeExtent(0, 5, 0, 5, 0, 5)
        wavelet.SetCenter(2.5, 2.5, 2.5)
        turn = vtkTransform()
        turn.RotateZ(20.0)
        turned = vtkTransformFilter()
        turned.SetTransform(turn)
        turned.SetInputConnection(wavelet.GetOutputPort())
        turned.Update()
        block = turned.GetOutput()
    cells = vtkDataSetTriangleFilter() if name == "worst" else vtkAppendFilter()
    cells.SetInputData(block)
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetInputConnection(cells.GetOutputPort())
    writer.SetFileName(path)
    if not writer.Write():
        raise SystemExit(f"cannot write {path}")


def scene_source(name):
    """(source, point array, camera kind, description) of a scene."""
    if name == "limb":
        # The legacy reader reads on the first rank only.
        reader = LegacyVTKReader(FileNames=[os.path.join(DATA, "limb_ugrid.vtk")])
        points = CellDatatoPointData(Input=reader)
        return points, "chem_0", "oblique", "Data/limb_ugrid.vtk, chem_0 cell data to points"
    path = f"{args.out}-mesh.vtu"
    write_mesh(name, path)
    mesh = XMLUnstructuredGridReader(FileName=[path])
    if name == "worst":
        return (mesh, "RTData", "axis", "Wavelet 0..5 (5^3 voxels) turned 20 deg about z, "
                "split into 5 tets per voxel (vtkDataSetTriangleFilter, as Tetrahedralize), "
                "RTData")
    if name == "hex":
        return (mesh, "RTData", "axis", "Wavelet 0..5 (5^3 voxels) turned 20 deg about z as "
                "125 hexahedra, RTData")
    return (mesh, "Density", "oblique",
            "NASA combustion chamber (PLOT3D) as 43,008 hexahedra, Density")


source, array, camera_kind, description = scene_source(args.scene)
source.UpdatePipeline()
info = source.GetDataInformation()
bounds = list(info.GetBounds())
lo, hi = source.PointData[array].GetRange()
input_types = collections.Counter()
input_digest = None
grid = servermanager.Fetch(source)
if grid is not None and hasattr(grid, "GetCellType"):
    input_types.update(grid.GetCellType(i) for i in range(grid.GetNumberOfCells()))
    # The driver checks that every run rendered the serial run's mesh.
    digest = hashlib.md5()
    for data in (grid.GetPoints().GetData(), grid.GetCells().GetConnectivityArray(),
                 grid.GetPointData().GetArray(array)):
        digest.update(numpy_support.vtk_to_numpy(data).tobytes())
    input_digest = digest.hexdigest()

view = comparison_view(args.size)

display = Show(source, view)
representation_ok = bool(display.SetRepresentationType("Volume"))
available = list(display.GetProperty("SelectMapper").Available)
ColorBy(display, ("POINTS", array))
fixed_ramps(array, lo, hi)
centre = [(bounds[2 * i] + bounds[2 * i + 1]) / 2.0 for i in range(3)]
sides = [bounds[2 * i + 1] - bounds[2 * i] for i in range(3)]
unit_distance = (args.unit_distance or UNIT_DISTANCE[args.scene]) * max(sides)
display.ScalarOpacityUnitDistance = unit_distance

if camera_kind == "axis":
    view.CameraParallelProjection = 1
    view.CameraFocalPoint = centre
    view.CameraPosition = [centre[0], centre[1], centre[2] + 3.0 * max(sides)]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelScale = 0.55 * max(sides[0], sides[1])
else:
    radius = 0.5 * math.sqrt(sum(s * s for s in sides))
    distance = radius / math.sin(math.radians(15.0)) * ZOOM[args.scene]
    az, el = math.radians(30.0), math.radians(20.0)
    view.CameraParallelProjection = 0
    view.CameraFocalPoint = centre
    view.CameraPosition = [
        centre[0] + distance * math.cos(el) * math.sin(az),
        centre[1] + distance * math.sin(el),
        centre[2] + distance * math.cos(el) * math.cos(az),
    ]
    view.CameraViewUp = [0.0, 1.0, 0.0]
view.CameraViewAngle = 30.0
# The camera is set, not fitted: paraview.simple's first Render() would reset it.
_DisableFirstRenderCameraReset()


def plain(value):
    """A property's value as JSON: ParaView returns property objects for some string values."""
    if isinstance(value, (int, float, str)):
        return value
    values = list(value)
    return values[0] if len(values) == 1 else values


def composite_boxes():
    """The boxes ParaView's ordered compositing sorts the ranks' images by (the k-d tree cuts
    after resizing to the number of ranks), one per rank; [] when nothing was composited."""
    renderer = view.GetClientSideObject().GetRenderer()
    render_pass = renderer.GetPass()
    while render_pass is not None and not hasattr(render_pass, "GetOrderedCompositingHelper"):
        render_pass = render_pass.GetDelegatePass() if hasattr(
            render_pass, "GetDelegatePass") else None
    helper = render_pass.GetOrderedCompositingHelper() if render_pass is not None else None
    boxes = []
    for rank in range(ranks if helper is not None else 0):
        box = helper.GetBoundingBox(rank)
        if box.IsValid():
            values = [0.0] * 6
            box.GetBounds(values)
            boxes.append(values)
    return boxes


def delivered_piece():
    """Rank 0's part of what the representation renders: cell count, cell types, bounds."""
    representation = display.GetClientSideObject().GetActiveRepresentation()
    manager = view.GetClientSideObject().GetDeliveryManager()
    piece = manager.GetDeliveredPiece(representation, False)
    if piece is None:
        return None
    types = collections.Counter()
    if hasattr(piece, "GetCellType"):
        types.update(piece.GetCellType(i) for i in range(piece.GetNumberOfCells()))
    return {"class": piece.GetClassName(), "cells": piece.GetNumberOfCells(),
            "cell_types": {str(k): v for k, v in sorted(types.items())},
            "bounds": list(piece.GetBounds())}


ranks = servermanager.vtkProcessModule.GetProcessModule().GetNumberOfLocalPartitions()
record = {
    "scene": args.scene,
    "description": description,
    "ranks": ranks,
    "representation_ok": representation_ok,
    "available": available,
    "size": list(args.size),
    "array": array,
    "range": [lo, hi],
    "unit_distance": unit_distance,
    "bounds": bounds,
    "input_cells": info.GetNumberOfCells(),
    "input_cell_types": {str(k): v for k, v in sorted(input_types.items())},
    "input_digest": input_digest,
    "mappers": {},
}
for mapper in args.mappers:
    if mapper not in available:
        record["mappers"][mapper] = {"error": f"not offered (SelectMapper offers {available})"}
        continue
    display.SelectMapper = mapper
    start = time.perf_counter()
    Render(view)
    seconds = time.perf_counter() - start
    png = f"{args.out}-{mapper.replace(' ', '_')}.png"
    start = time.perf_counter()
    SaveScreenshot(png, view, ImageResolution=list(args.size), TransparentBackground=0)
    record["mappers"][mapper] = {
        "selected": plain(display.SelectMapper),
        "png": png,
        "render_seconds": seconds,
        "screenshot_seconds": time.perf_counter() - start,
        "delivered_piece_rank0": delivered_piece(),
    }
    print(f"{args.scene} {ranks} rank(s) {mapper}: {seconds:.2f} s", flush=True)

camera = view.GetActiveCamera()
record["camera"] = {
    "position": list(camera.GetPosition()),
    "focal_point": list(camera.GetFocalPoint()),
    "view_up": list(camera.GetViewUp()),
    "view_angle": camera.GetViewAngle(),
    "parallel_projection": bool(camera.GetParallelProjection()),
    "parallel_scale": camera.GetParallelScale(),
    "clipping_range": list(camera.GetClippingRange()),
}
record["boxes"] = composite_boxes()
with open(args.out + ".json", "w") as f:
    json.dump(record, f, indent=1)
print("wrote", args.out + ".json", flush=True)
