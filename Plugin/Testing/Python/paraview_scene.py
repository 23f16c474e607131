"""A pvbatch script (run by bin/meray pvbatch, serial or with --np N) that renders the
tetrahedralised Wavelet as Volume with a chosen mapper, writes the screenshot and a JSON record
of what it did (mapper list, camera, property values, per-frame times) for test_paraview.py.

  bin/meray pvbatch [--np N] paraview_scene.py --out PREFIX [--mapper ME-Ray] [--set NAME=VALUE]...
  MERAY_SCENE_ARGS="--out PREFIX --gui" bin/meray paraview paraview_scene.py   (the GUI)

With --gui the scene is shown in the GUI's own view, at the view's size, and the GUI stays up:
the record is written after the first still render, and every later frame of the window appends
a JSON line to PREFIX.frames (the mapper's ray spacing, camera, window size, time), so that a
test can read the screen (xwd), drag the mouse and match each picture to its frame.

The first frame (pipeline update, redistribution over the ranks, render) is timed on its own,
then --frames still renders of the same view. --timer-log adds every rank's ParaView timer log
of each of these phases (gathered by ParaView to rank 0) and each rank's memory use to the
record.
"""
import argparse
import json
import math
import os
import re
import shlex
import sys
import time

from paraview import servermanager
from paraview.simple import (
    ColorBy,
    CreateRenderView,
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    GetOpacityTransferFunction,
    Hide,
    OpenDataFile,
    Render,
    SaveData,
    SaveScreenshot,
    Show,
    Slice,
    Tetrahedralize,
    Wavelet,
    _DisableFirstRenderCameraReset,
)

parser = argparse.ArgumentParser()
parser.add_argument("--out", required=True, help="output prefix: PREFIX.png, PREFIX.json")
parser.add_argument("--mapper", default="ME-Ray")
parser.add_argument("--extent", type=int, default=10, help="Wavelet extent -N..N per axis")
parser.add_argument("--size", type=int, nargs=2, default=[256, 256])
parser.add_argument("--azimuth", type=float, default=30.0)
parser.add_argument("--elevation", type=float, default=20.0)
parser.add_argument("--frames", type=int, default=1, help="extra still frames to time")
parser.add_argument("--save-grid", help="write the tetrahedralised grid to this .vtu")
parser.add_argument("--grid", help="render this .vtu (point array RTData, made from the Wavelet "
                                   "of --extent) instead of the tetrahedralised Wavelet")
parser.add_argument("--set", action="append", default=[], help="display property NAME=VALUE")
parser.add_argument("--interactive", action="store_true",
                    help="after the screenshot: record an interactive and a still render")
parser.add_argument("--gui", action="store_true",
                    help="render in the GUI's view, log its frames, leave the GUI running")
parser.add_argument("--background", type=int, nargs=3, default=[0, 0, 0],
                    help="the view's background colour in bytes")
parser.add_argument("--slice", type=float,
                    help="an opaque plane x = SLICE through the volume; also PREFIX_slice.png, "
                         "the plane alone")
parser.add_argument("--timer-log", action="store_true",
                    help="record every rank's timer log per phase and memory use")
# The GUI runs a --script without arguments: they come from the environment then.
args = parser.parse_args(sys.argv[1:] or shlex.split(os.environ.get("MERAY_SCENE_ARGS", "")))

timer_log = None
if args.timer_log:
    from paraview.benchmark import logbase

    logbase.maximize_logs()  # room for every entry, no threshold
    timer_log = servermanager.ProxyManager().NewProxy("misc", "TimerLog")


def camera_record(camera):
    """A vtkCamera as the JSON record's "camera": what the VTK-module render sets up again."""
    return {
        "position": list(camera.GetPosition()),
        "focal_point": list(camera.GetFocalPoint()),
        "view_up": list(camera.GetViewUp()),
        "view_angle": camera.GetViewAngle(),
        "clipping_range": list(camera.GetClippingRange()),
    }


def rank_logs():
    """Every rank's timer log since the last call, by rank; then empty logs on all ranks."""
    logbase.get_logs()
    logs = {str(log.rank): [line for line in log.lines if line.strip()] for log in logbase.logs}
    timer_log.InvokeCommand("ResetLog")
    return logs


def rank_memory():
    """Each rank's resident memory now, in KiB (ParaView's vtkPVMemoryUseInformation)."""
    session = servermanager.ActiveConnection.Session
    info = servermanager.vtkPVMemoryUseInformation()
    session.GatherInformation(session.CLIENT_AND_SERVERS, info, 0)
    return {str(info.GetRank(i)): info.GetProcMemoryUse(i) for i in range(info.GetSize())}


if args.grid:
    grid = OpenDataFile(args.grid)
else:
    wavelet = Wavelet()
    wavelet.WholeExtent = [-args.extent, args.extent] * 3
    grid = Tetrahedralize(Input=wavelet)
if args.save_grid:
    SaveData(args.save_grid, proxy=grid)

view = GetActiveViewOrCreate("RenderView") if args.gui else CreateRenderView()
if not args.gui:
    view.ViewSize = list(args.size)  # the GUI's view has the widget's size
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = [c / 255.0 for c in args.background]
# FXAA changes silhouettes by tens of bytes (docs/paraview.md); the comparisons are with it off.
view.UseFXAA = 0

display = Show(grid, view)
if args.gui:
    # A user's way there: the grid shown as a surface first, then as Volume with ParaView's
    # default mapper, then switched to ME-Ray (the way that left the view empty, issue 23).
    view.ResetCamera()
    Render(view)
representation_ok = bool(display.SetRepresentationType("Volume"))
if args.gui:
    ColorBy(display, ("POINTS", "RTData"))
    Render(view)
available = list(display.GetProperty("SelectMapper").Available)
display.SelectMapper = args.mapper
ColorBy(display, ("POINTS", "RTData"))
lo, hi = grid.PointData["RTData"].GetRange()
# Fixed 2-point functions in RGB space, not discretised: the VTK-module render builds the same.
color = GetColorTransferFunction("RTData")
color.AutomaticRescaleRangeMode = "Never"
color.ColorSpace = "RGB"
color.Discretize = 0
color.RGBPoints = [lo, 0.1, 0.2, 0.9, hi, 0.9, 0.4, 0.1]
opacity = GetOpacityTransferFunction("RTData")
opacity.Points = [lo, 0.0, 0.5, 0.0, hi, 1.0, 0.5, 0.0]
display.ScalarOpacityUnitDistance = 2.0 * args.extent / 10.0
for assignment in args.set:
    name, value = assignment.split("=", 1)
    try:
        value = float(value) if "." in value else int(value)
    except ValueError:
        pass
    setattr(display, name, value)

# A camera around the grid's centre: the same values go to the VTK-module render.
radius = args.extent * math.sqrt(3.0)
distance = radius / math.sin(math.radians(15.0)) * 1.05
az, el = math.radians(args.azimuth), math.radians(args.elevation)
view.CameraFocalPoint = [0.0, 0.0, 0.0]
view.CameraPosition = [
    distance * math.cos(el) * math.sin(az),
    distance * math.sin(el),
    distance * math.cos(el) * math.cos(az),
]
view.CameraViewUp = [0.0, 1.0, 0.0]
view.CameraViewAngle = 30.0
view.CameraParallelProjection = 0



def plain(value):
    """A property's value as JSON: ParaView returns property objects for some string values."""
    if isinstance(value, (int, float, str)):
        return value
    values = list(value)
    return values[0] if len(values) == 1 else values


plane = None
if args.slice is not None:
    # Opaque geometry in the same view: the rays must stop at its depth (the z-buffer).
    plane = Slice(Input=wavelet)
    plane.SliceType = "Plane"
    plane.SliceType.Origin = [args.slice, 0.0, 0.0]
    plane.SliceType.Normal = [1.0, 0.0, 0.0]
    plane_display = Show(plane, view)
    ColorBy(plane_display, None)
    plane_display.AmbientColor = [0.2, 0.8, 0.2]
    plane_display.DiffuseColor = [0.2, 0.8, 0.2]

# paraview.simple's first Render() renders, fits the camera to the data and renders again:
# fitting it first gives the same camera with one render.
view.ResetCamera()
_DisableFirstRenderCameraReset()
logs = {"pipeline": rank_logs()} if timer_log else {}
start = time.perf_counter()
Render(view)
first = time.perf_counter() - start
if timer_log:
    logs["first"] = rank_logs()
    logs["later"] = []
later = []
for _ in range(args.frames):
    view.CameraPosition = view.CameraPosition  # still render again, same camera
    start = time.perf_counter()
    view.StillRender()
    later.append(time.perf_counter() - start)
    if timer_log:
        logs["later"].append(rank_logs())
if not args.gui:
    SaveScreenshot(args.out + ".png", view, ImageResolution=list(args.size),
                   TransparentBackground=0)
if plane is not None:
    Hide(grid, view)
    SaveScreenshot(args.out + "_slice.png", view, ImageResolution=list(args.size),
                   TransparentBackground=0)
    Show(grid, view)
camera = view.GetActiveCamera()
record = {
    "representation_ok": representation_ok,
    "available": available,
    "mapper": plain(display.SelectMapper),
    "ranks": servermanager.vtkProcessModule.GetProcessModule().GetNumberOfLocalPartitions(),
    "range": [lo, hi],
    "unit_distance": plain(display.ScalarOpacityUnitDistance),
    "size": list(view.GetRenderWindow().GetSize()) if args.gui else list(args.size),
    "background": list(args.background),
    "camera": camera_record(camera),
    "properties": {
        name: plain(getattr(display, name))
        for name in display.ListProperties()
        if name.startswith("MERay") and not name.startswith("MERayLast")  # settings only
    },
    "first_frame_seconds": first,
    "later_frame_seconds": later,
}
if timer_log:
    record["timer_logs"] = logs
    record["memory_kib"] = rank_memory()


def log_frames(path):
    """From now on every frame of the view's window appends a JSON line to `path`."""
    # The ray spacing comes from the mapper's timer-log mark, not from the proxy: a property
    # update inside a frame would make the GUI render again, for ever.
    from vtkmodules.vtkCommonSystem import vtkTimerLog

    vtkTimerLog.SetMaxEntries(100000)
    vtkTimerLog.ResetLog()
    vtkTimerLog.SetLogging(1)
    window = view.GetRenderWindow()
    spacing = re.compile(r"ME-Ray rank: .* rays, ([0-9.]+) px apart")
    sample_distance = [last_render()["sample_distance"]]

    def frame(caller, event):
        cam = view.GetActiveCamera()
        marks = [spacing.search(vtkTimerLog.GetEventString(i) or "")
                 for i in range(vtkTimerLog.GetNumberOfEvents())]
        vtkTimerLog.ResetLog()
        marks = [float(m.group(1)) for m in marks if m]
        if not marks:
            return  # a frame without the volume (e.g. a widget repaint)
        entry = {
            "time": time.time(),
            "sample_distance": marks[-1],
            "volume_frames": len(marks),
            "size": list(window.GetSize()),
            "camera": camera_record(cam),
        }
        with open(path, "a") as f:
            f.write(json.dumps(entry) + "\n")

    with open(path, "a") as f:  # the first still render, already on the screen
        f.write(json.dumps({"time": time.time(), "sample_distance": sample_distance[0],
                            "volume_frames": 1, "size": list(window.GetSize()),
                            "camera": record["camera"]}) + "\n")
    window.AddObserver("EndEvent", frame)


def last_render():
    display.UpdatePropertyInformation()
    return {
        "sample_distance": display.GetProperty("MERayLastImageSampleDistance").GetData(),
        "seconds": display.GetProperty("MERayLastRenderSeconds").GetData(),
    }


if args.interactive and args.mapper == "ME-Ray":
    record["still_render"] = last_render()
    camera.Azimuth(10.0)
    view.InteractiveRender()
    record["interactive_render"] = last_render()
    view.StillRender()
    record["still_render_after"] = last_render()
if args.gui:
    log_frames(args.out + ".frames")  # before the record, which tells the test to start
# Written whole, then renamed: the GUI test starts reading as soon as the name exists.
with open(args.out + ".json.part", "w") as f:
    json.dump(record, f, indent=1)
os.replace(args.out + ".json.part", args.out + ".json")
print("wrote", args.out + (".json" if args.gui else ".png"), flush=True)
