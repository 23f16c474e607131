"""A pvbatch script (bin/meray pvbatch [--np N] seam_scene.py ...) that renders grids read from
.vtu files as Volume, one after the other in the same view, with fixed transfer functions and
camera, FXAA off, and writes PREFIX_<name>.png for each: serial and parallel images of the same
cells, for test_paraview.py's seam test and scripts/paraview_seams.py.

  seam_scene.py --out PREFIX --grid NAME=FILE [--grid ...] --camera PX,PY,PZ,FX,FY,FZ
                [--mapper ME-Ray] [--size W H] [--unit-distance D] [--set NAME=VALUE]...

The grids come from a reader on rank 0 (the same cells on every run); ParaView redistributes
them over the ranks for volume rendering. The array is the point array "s".
"""
import argparse
import os
import sys

from paraview.simple import (
    ColorBy,
    Delete,
    Hide,
    Render,
    SaveScreenshot,
    Show,
    XMLUnstructuredGridReader,
)

# The view and ramps scripts/paraview_seams_scene.py sets up too.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir,
                                os.pardir, "Testing", "Support"))
from pvscene import comparison_view, fixed_ramps  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("--out", required=True)
parser.add_argument("--grid", action="append", required=True, help="NAME=FILE")
# One comma-separated value: pvbatch takes a lone "-30" for an option of its own.
parser.add_argument("--camera", required=True, help="PX,PY,PZ,FX,FY,FZ: position, focal point")
parser.add_argument("--mapper", default="ME-Ray")
parser.add_argument("--size", type=int, nargs=2, default=[300, 300])
parser.add_argument("--unit-distance", type=float, default=0.8)
parser.add_argument("--set", action="append", default=[], help="display property NAME=VALUE")
args = parser.parse_args()
camera = [float(v) for v in args.camera.split(",")]

view = comparison_view(args.size)
view.CameraPosition = camera[:3]
view.CameraFocalPoint = camera[3:]
view.CameraViewUp = [0.0, 0.0, 1.0]
view.CameraViewAngle = 30.0
view.CameraParallelProjection = 0

for spec in args.grid:
    name, path = spec.split("=", 1)
    reader = XMLUnstructuredGridReader(FileName=[path])
    display = Show(reader, view)
    assert display.SetRepresentationType("Volume")
    display.SelectMapper = args.mapper
    ColorBy(display, ("POINTS", "s"))
    fixed_ramps("s", *reader.PointData["s"].GetRange())
    display.ScalarOpacityUnitDistance = args.unit_distance
    for assignment in args.set:
        key, value = assignment.split("=", 1)
        try:
            value = float(value) if "." in value else int(value)
        except ValueError:
            pass
        setattr(display, key, value)
    Render(view)
    SaveScreenshot(f"{args.out}_{name}.png", view, ImageResolution=list(args.size),
                   TransparentBackground=0)
    Hide(reader, view)
    Delete(reader)
print("wrote", args.out, flush=True)
