"""VTK render windows for volumes read back as NumPy, and the model of what VTK's ray-cast mappers'
display step does to their image: what a test and a script need to hold a VTK mapper's window
to an exact image.

Why here: the tests (through conftest's ``tools``) and scripts/robustness_table.py, which
judges VTK's Bunyk and ZSweep windows by the oracle as test_render_oracle does, must open
windows and model the display the same way, or the table and the test disagree about the same
pixel. A script importing conftest would also import pytest and every fixture; this module
needs only VTK and meray.
"""

import numpy as np

import meray
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkRenderingCore import (
    vtkRenderer,
    vtkRenderWindow,
    vtkVolume,
    vtkWindowToImageFilter,
)

_X_DISPLAY = []


def shared_x_display():
    """One X display connection for every test window of the process, opened with retries.

    On this platform XOpenDisplay fails now and then (measured: 63 of 2000 attempts on an idle
    Xvfb), and vtkXOpenGLRenderWindow aborts the whole process when it cannot connect. Opening
    the connection once, here, with retries, and handing it to every window (SetDisplayId: the
    window then neither opens nor closes a connection) makes window tests independent of that.
    Returns the Display* as a VTK void-pointer string, or None (no X, or no libX11)."""
    if _X_DISPLAY:
        return _X_DISPLAY[0]
    pointer = meray.render.open_x_display()
    _X_DISPLAY.append(pointer)
    return pointer


class Window:
    """A render window with one renderer (black background by default), off screen unless
    `on_screen` (a window of its own on the X display, what a person sees)."""

    def __init__(self, width, height=None, background=(0.0, 0.0, 0.0), on_screen=False):
        height = width if height is None else height
        self.width, self.height = width, height
        self.window = vtkRenderWindow()
        display = shared_x_display() if self.window.IsA("vtkXOpenGLRenderWindow") else None
        if display is not None:
            self.window.SetDisplayId(display)
        self.window.SetOffScreenRendering(0 if on_screen else 1)
        self.window.SetSize(width, height)
        self.window.SetMultiSamples(0)
        self.renderer = vtkRenderer()
        self.renderer.SetBackground(*background)
        self.window.AddRenderer(self.renderer)

    def add_volume(self, mapper, prop):
        volume = vtkVolume()
        volume.SetMapper(mapper)
        volume.SetProperty(prop)
        self.renderer.AddVolume(volume)
        return volume

    def render(self, camera):
        self.renderer.SetActiveCamera(camera)
        self.window.Render()
        return self.grab()

    def grab(self):
        """The window's RGBA as floats in [0, 1] (bytes / 255), (h, w, 4), rows top first."""
        w2i = vtkWindowToImageFilter()
        w2i.SetInput(self.window)
        w2i.SetInputBufferTypeToRGBA()
        w2i.ReadFrontBufferOff()
        w2i.ShouldRerenderOff()
        w2i.Update()
        data = vtk_to_numpy(w2i.GetOutput().GetPointData().GetScalars())
        image = data.reshape(self.height, self.width, 4).astype(np.float64) / 255.0
        return image[::-1].copy()

    def close(self):
        self.window.Finalize()


def display_resample(rgba, truncate=False):
    """Models what vtkRayCastImageDisplayHelper does to an image of one texel per viewport pixel
    (VTK's ray-cast mappers; meray's mapper avoids it, see conftest's ``window_bytes``): it is quantised to
    bytes (rounded, or truncated as VTK's mappers do), uploaded as a texture whose first and last
    texel centres are pinned to the quad's edges (a half-texel inset) and drawn with linear
    filtering, so window pixel i samples texel (n - 1) (i + 0.5) / n. Input and output:
    (h, w, 4) floats in [0, 1], rows top first; the output is in byte units / 255 (unrounded).
    """
    tex = np.floor(np.clip(rgba, 0.0, 1.0) * 255.0 + (0.0 if truncate else 0.5))[::-1]  # GL rows

    def taps(n):
        t = (n - 1) * (np.arange(n) + 0.5) / n
        i0 = np.floor(t).astype(int)
        return i0, np.minimum(i0 + 1, n - 1), t - i0

    h, w = tex.shape[:2]
    x0, x1, fx = taps(w)
    y0, y1, fy = taps(h)
    rows = tex[:, x0] * (1 - fx)[None, :, None] + tex[:, x1] * fx[None, :, None]
    out = rows[y0] * (1 - fy)[:, None, None] + rows[y1] * fy[:, None, None]
    return out[::-1] / 255.0
