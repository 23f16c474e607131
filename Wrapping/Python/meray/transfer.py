"""A transfer function that shows a field: a linear or logarithmic scale, an opacity ramp over
the array's range or over its 2nd to 98th percentiles, and named colour maps (ParaView's
"Cool to Warm", matplotlib's "Viridis" and "Inferno", meray's blue-white-orange default).

Stress, strain and concentration fields span decades: on a linear ramp all but the largest
values get the bottom colour and no opacity, and the picture is black. On a log scale the
colour and the opacity follow log(value), as nodes placed log-uniformly (NODES of them; the
mapper interpolates linearly between nodes, so the scale is log to within the spacing).
"""

import math

# Nodes of a log scale, and of a colour map sampled from matplotlib.
NODES = 64
DECADES_FOR_LOG = 3.0
PERCENTILES = (2.0, 98.0)

COLORMAPS = ("default", "Cool to Warm", "Viridis", "Inferno")


def colormap(name):
    """A function t in [0, 1] -> (r, g, b) for a colour map name (COLORMAPS)."""
    if name == "default":
        stops = [(0.0, (0.1, 0.2, 0.9)), (0.5, (0.9, 0.9, 0.9)), (1.0, (0.9, 0.4, 0.1))]
        return lambda t: _piecewise(stops, t)
    if name == "Cool to Warm":
        # ParaView's "Cool to Warm" (Moreland's diverging map) in its diverging colour space,
        # as vtkColorTransferFunction interpolates it.
        from vtkmodules.vtkRenderingCore import vtkColorTransferFunction

        ctf = vtkColorTransferFunction()
        ctf.SetColorSpaceToDiverging()
        ctf.AddRGBPoint(0.0, 0.231373, 0.298039, 0.752941)
        ctf.AddRGBPoint(0.5, 0.865003, 0.865003, 0.865003)
        ctf.AddRGBPoint(1.0, 0.705882, 0.0156863, 0.14902)
        return lambda t: tuple(ctf.GetColor(min(1.0, max(0.0, t))))
    if name in ("Viridis", "Inferno"):
        try:
            from matplotlib import colormaps
        except ImportError:
            raise ValueError(f"the colour map '{name}' needs matplotlib (Debian "
                             "python3-matplotlib; scripts/setup.sh installs it)") from None
        cmap = colormaps[name.lower()]
        return lambda t: tuple(float(c) for c in cmap(min(1.0, max(0.0, t)))[:3])
    raise ValueError(f"unknown colour map '{name}'; known: {', '.join(COLORMAPS)}")


def _piecewise(stops, t):
    t = min(1.0, max(0.0, t))
    for (t0, c0), (t1, c1) in zip(stops, stops[1:]):
        if t <= t1:
            w = (t - t0) / (t1 - t0)
            return tuple(a + w * (b - a) for a, b in zip(c0, c1))
    return stops[-1][1]


def decades(lo, hi):
    """How many decades [lo, hi] spans (0 when lo <= 0: no log scale)."""
    return math.log10(hi / lo) if lo > 0 and hi > lo else 0.0


def choose_scale(scale, lo, hi):
    """"linear" or "log" for ``scale`` ("auto": log when [lo, hi] spans more than
    DECADES_FOR_LOG decades of positive values); ValueError for log on a range reaching 0."""
    if scale == "auto":
        return "log" if decades(lo, hi) > DECADES_FOR_LOG else "linear"
    if scale == "log" and not lo > 0:
        raise ValueError(f"--scale log needs positive values; the range is [{lo:.6g}, {hi:.6g}] "
                         "(give --range LO HI with LO > 0)")
    return scale


def percentile_range(array, positive=False):
    """The 2nd and 98th percentiles of component 0 of a VTK array (of its positive values when
    ``positive``), or None when there are none."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy

    values = vtk_to_numpy(array)
    values = values[:, 0] if values.ndim > 1 else values
    values = values[np.isfinite(values)]
    if positive:
        values = values[values > 0]
    if values.size == 0:
        return None
    lo, hi = np.percentile(values, PERCENTILES)
    return float(lo), float(hi)


def field_property(lo, hi, scale="linear", colors="default", opacity=1.0, unit_distance=1.0):
    """A vtkVolumeProperty whose colour map and opacity ramp 0 -> ``opacity`` run over
    [lo, hi] on a linear or log ``scale`` (values below lo take the bottom, above hi the top)."""
    from .render import transfer_property

    color_of = colormap(colors)
    if scale == "log":
        ratio = hi / lo
        values = [lo * ratio ** (k / (NODES - 1)) for k in range(NODES)]
        ts = [k / (NODES - 1) for k in range(NODES)]
    else:
        samples = 3 if colors == "default" else 33
        values = [lo + (hi - lo) * k / (samples - 1) for k in range(samples)]
        ts = [k / (samples - 1) for k in range(samples)]
    color_points = [(v, color_of(t)) for v, t in zip(values, ts)]
    opacity_points = [(v, opacity * t) for v, t in zip(values, ts)]
    if scale == "linear":
        opacity_points = [(lo, 0.0), (hi, opacity)]
    return transfer_property(color_points, opacity_points, unit_distance)
