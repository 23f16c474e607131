"""Convenience layer over vtkMERayVolumeMapper: transfer functions, window-less rendering to
NumPy, PNG output (and a PNG read back), and errors raised as Python exceptions."""

import math

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkCommand, vtkFloatArray
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
from vtkmodules.vtkIOImage import vtkPNGReader, vtkPNGWriter
from vtkmodules.vtkRenderingCore import (
    vtkCamera,
    vtkColorTransferFunction,
    vtkVolume,
    vtkVolumeProperty,
)


class MERayError(RuntimeError):
    """Raised when vtkMERayVolumeMapper rejects its input or cannot render."""


def transfer_property(color_points, opacity_points, unit_distance=1.0):
    """A vtkVolumeProperty from ``[(scalar, (r, g, b)), ...]`` colour nodes and
    ``[(scalar, opacity), ...]`` opacity nodes, linear interpolation."""
    ctf = vtkColorTransferFunction()
    for scalar, rgb in color_points:
        ctf.AddRGBPoint(scalar, *rgb)
    otf = vtkPiecewiseFunction()
    for scalar, value in opacity_points:
        otf.AddPoint(scalar, value)
    prop = vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(unit_distance)
    prop.SetInterpolationTypeToLinear()
    return prop


def default_property(scalar_range, opacity=0.5, unit_distance=1.0):
    """A blue-to-orange colour ramp and a 2-point opacity ramp over ``scalar_range``."""
    lo, hi = scalar_range
    if not hi > lo:
        hi = lo + 1.0
    colors = [(lo, (0.1, 0.2, 0.9)), (0.5 * (lo + hi), (0.9, 0.9, 0.9)), (hi, (0.9, 0.4, 0.1))]
    return transfer_property(colors, [(lo, 0.0), (hi, opacity)], unit_distance)


def make_volume(mapper, prop):
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    return volume


def fit_camera(bounds, azimuth=0.0, elevation=0.0, zoom=1.0, parallel=False, view_angle=30.0):
    """A camera looking at the centre of ``bounds`` from +z, rotated, zoomed, reset to fit."""
    from vtkmodules.vtkRenderingCore import vtkRenderer

    ren = vtkRenderer()  # only used for its ResetCamera geometry, never rendered
    camera = vtkCamera()
    camera.SetViewAngle(view_angle)
    camera.SetParallelProjection(bool(parallel))
    ren.SetActiveCamera(camera)
    ren.ResetCamera(bounds)
    camera.Azimuth(azimuth)
    camera.Elevation(elevation)
    camera.OrthogonalizeViewUp()
    ren.ResetCamera(bounds)
    # VTK 9.1's ResetCamera sets the view angle to 30 degrees and fits the bounding sphere for
    # that (distance r / sin 15 deg): moved to the distance that fits it at the angle asked.
    if not parallel:
        camera.Dolly(math.sin(math.radians(view_angle) / 2) / math.sin(math.radians(15.0)))
        camera.SetViewAngle(view_angle)
    camera.Zoom(zoom)
    ren.ResetCameraClippingRange(bounds)
    return camera


class _ErrorCatcher:
    def __init__(self, mapper):
        self.messages = []
        self.mapper = mapper
        self.tag = mapper.AddObserver(vtkCommand.ErrorEvent, self)

    def __call__(self, obj, event, calldata=None):
        self.messages.append(event)

    def close(self):
        self.mapper.RemoveObserver(self.tag)


def render_array(mapper, volume, camera, width, height, path_length=False):
    """Renders with no window: returns an (height, width, 4) float32 premultiplied RGBA array,
    rows top first (and the path-length image when asked). Raises MERayError on failure."""
    rgba = vtkFloatArray()
    lengths = vtkFloatArray() if path_length else None
    catcher = _ErrorCatcher(mapper)
    try:
        ok = mapper.RenderToImage(volume, camera, int(width), int(height), rgba, lengths)
    finally:
        catcher.close()
    if not ok:
        raise MERayError(mapper.GetLastErrorMessage() or "vtkMERayVolumeMapper failed")
    image = vtk_to_numpy(rgba).reshape(height, width, 4)[::-1].copy()
    if path_length:
        return image, vtk_to_numpy(lengths).reshape(height, width)[::-1].copy()
    return image


class RayView:
    """The rays vtkMERayVolumeMapper.ComputeRayView gives: ray (i, j) of width x height goes
    through x0 + (i + offset) dx, y0 + (j + offset) dy of the view frame (perspective: from the
    eye at its origin, direction (x, y, 1); parallel: along z), and ``matrix`` (row-major 4x4)
    maps data coordinates minus ``origin`` into that frame (z forward)."""

    def __init__(self, values, width, height):
        self.perspective = values[0] != 0.0
        self.width, self.height = int(width), int(height)
        self.x0, self.dx, self.y0, self.dy, self.offset = values[1:6]
        self.matrix = list(values[6:22])
        self.origin = list(values[22:25])


def ray_view(mapper, volume, camera, width, height):
    """The rays ``mapper.RenderToImage(volume, camera, width, height, ...)`` casts, as a
    RayView (the image is width x height rays at ImageSampleDistance 1): the view the renderer
    builds, for independent checks that must cast the very same rays. Raises MERayError."""
    values = [0.0] * 25
    catcher = _ErrorCatcher(mapper)
    try:
        ok = mapper.ComputeRayView(volume, camera, int(width), int(height), values)
    finally:
        catcher.close()
    if not ok:
        raise MERayError(mapper.GetLastErrorMessage() or "vtkMERayVolumeMapper failed")
    scale = mapper.GetImageSampleDistance()
    return RayView(values, max(1, int(width / scale)), max(1, int(height / scale)))


def grid_ray_view(grid, camera, width, height, ray_offset=0.5, volume=None):
    """ray_view for ``grid`` seen by ``camera`` at width x height with RayOffset
    ``ray_offset`` (``volume``: its matrix; identity if None), whatever its arrays: the rays
    depend on its points alone."""
    from vtkmodules.vtkCommonCore import vtkDoubleArray
    from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid

    from .merayFilters import vtkMERayVolumeMapper

    probe = vtkUnstructuredGrid()
    probe.CopyStructure(grid)
    ones = vtkDoubleArray()
    ones.SetNumberOfValues(grid.GetNumberOfPoints())
    ones.Fill(1.0)
    probe.GetPointData().SetScalars(ones)
    mapper = vtkMERayVolumeMapper()
    mapper.SetInputData(probe)
    mapper.SetRayOffset(ray_offset)
    placed = make_volume(mapper, transfer_property([(0.0, (1, 1, 1)), (2.0, (1, 1, 1))],
                                                   [(0.0, 1.0), (2.0, 1.0)]))
    if volume is not None:
        placed.SetUserMatrix(volume.GetMatrix())
    return ray_view(mapper, placed, camera, width, height)


def composite_over(rgba, background=(0.0, 0.0, 0.0)):
    """Composites premultiplied RGBA over a background colour: (h, w, 3) floats in [0, 1]."""
    bg = np.asarray(background, dtype=np.float64)
    rgb = rgba[..., :3].astype(np.float64) + (1.0 - rgba[..., 3:4]) * bg
    return np.clip(rgb, 0.0, 1.0)


def _to_bytes(rgb):
    """(h, w, 3) floats in [0, 1] -> uint8, rounded to nearest."""
    return (np.clip(rgb, 0, 1) * 255.0 + 0.5).astype(np.uint8)


def write_png(path, rgb):
    """Writes an (h, w, 3) float image in [0, 1] (rows top first) to a PNG file."""
    h, w, _ = rgb.shape
    data = np.ascontiguousarray(_to_bytes(rgb)[::-1])
    image = vtkImageData()
    image.SetDimensions(w, h, 1)
    image.GetPointData().SetScalars(numpy_to_vtk(data.reshape(-1, 3), deep=True))
    writer = vtkPNGWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(image)
    writer.Write()
    if writer.GetErrorCode():
        raise OSError(f"could not write {path}")


def read_png(path):
    """A PNG's pixels (this module's, ParaView's screenshots, anyone's): (height, width,
    components) uint8, rows top first like write_png() takes them. OSError for a file that is no
    PNG."""
    reader = vtkPNGReader()
    if not reader.CanReadFile(str(path)):
        raise OSError(f"{path} is not a PNG")
    reader.SetFileName(str(path))
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars())
    return pixels.reshape(h, w, -1)[::-1].copy()


def write_ppm(path, rgb):
    """Writes an (h, w, 3) float image in [0, 1] (rows top first) to a binary PPM (P6) file, the
    thesis' image format: the same 8-bit values as write_png()."""
    h, w, _ = rgb.shape
    with open(path, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (w, h))
        f.write(np.ascontiguousarray(_to_bytes(rgb)).tobytes())


def write_image(path, rgb):
    """write_ppm() for a .ppm path, else write_png()."""
    if str(path).lower().endswith(".ppm"):
        write_ppm(path, rgb)
    else:
        write_png(path, rgb)


def open_x_display():
    """An X display connection opened with retries, as a VTK void-pointer string for
    vtkRenderWindow.SetDisplayId, or None (no DISPLAY, or no libX11).

    On Xvfb here XOpenDisplay fails now and then (63 of 2000 attempts on an idle server) and
    vtkXOpenGLRenderWindow aborts the process when it cannot connect; a window given this
    connection neither opens nor closes one."""
    import os
    import time

    if not os.environ.get("DISPLAY"):
        return None
    try:
        import ctypes
        import ctypes.util

        xlib = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
        xlib.XOpenDisplay.restype = ctypes.c_void_p
        xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
        for _ in range(200):
            display = xlib.XOpenDisplay(None)
            if display:
                return "_%x_p_void" % display
            time.sleep(0.05)
    except OSError:
        pass
    return None
