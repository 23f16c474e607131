"""What the pvbatch scenes that compare images set up alike (Plugin/Testing/Python/seam_scene.py,
scripts/paraview_seams_scene.py): a view with nothing that differs between serial and parallel
renders, and the fixed transfer functions the VTK-module references build too. Imported inside
pvbatch only (ParaView's own VTK: never next to the meray package), by scenes that put this
folder on sys.path (the GUI runs paraview_scene.py without it, so that one keeps its own copy of
the ramps).

Why in Testing/Support: a plugin test's scene and a study's scene must agree on the view and
the ramps, or the study measures something the test does not hold; neither may import the other.
"""
from paraview.simple import CreateRenderView, GetColorTransferFunction, GetOpacityTransferFunction


def comparison_view(size):
    """A render view of `size` pixels: black background, no orientation axes, no FXAA."""
    view = CreateRenderView()
    view.ViewSize = list(size)
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0.0, 0.0, 0.0]
    # ParaView applies FXAA after compositing on ranks but before the volumes in serial: tens of
    # bytes at silhouettes that are no seam.
    view.UseFXAA = 0
    return view


def fixed_ramps(array, lo, hi):
    """Blue to orange in RGB, opacity 0 to 1, over [lo, hi]: two points each, not discretised."""
    color = GetColorTransferFunction(array)
    color.AutomaticRescaleRangeMode = "Never"
    color.ColorSpace = "RGB"
    color.Discretize = 0
    color.RGBPoints = [lo, 0.1, 0.2, 0.9, hi, 0.9, 0.4, 0.1]
    opacity = GetOpacityTransferFunction(array)
    opacity.Points = [lo, 0.0, 0.5, 0.0, hi, 1.0, 0.5, 0.0]
